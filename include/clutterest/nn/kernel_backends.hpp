#pragma once
// SIMD backends of the fused implicit kernels (nn/implicit_kernel.hpp). A backend is a vector
// type V of `lanes` floats with the few operations the kernels use, and the register blocking
// that fits its register file: a block of `groups` vectors of proposals (structure of arrays),
// `unroll` output units per pass, so unroll x groups accumulators stay in registers.
//
//   Portable  16 lanes, plain loops (any compiler and target; the reference of the others)
//   Avx2       8 lanes (16 ymm registers: 6 x 2 = 12 accumulators), with FMA
//   Avx512    16 lanes (32 zmm registers: 8 x 3 = 24 accumulators)
//
// Best is the widest one the compiler targets (-march=native on our own targets; installed
// headers impose no -march: users get whatever their flags give).

#include <cmath>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

namespace clutterest::nn::kernel {

/// Plain C++: one "vector" is 16 floats in an array; compilers vectorise the loops.
struct Portable {
  static constexpr int lanes = 16, groups = 3, unroll = 8;
  struct V {
    float v[lanes];
  };
  static V load(const float* p) {
    V r;
    for (int k = 0; k < lanes; ++k) r.v[k] = p[k];
    return r;
  }
  static void store(float* p, const V& a) {
    for (int k = 0; k < lanes; ++k) p[k] = a.v[k];
  }
  static V set1(float x) {
    V r;
    for (int k = 0; k < lanes; ++k) r.v[k] = x;
    return r;
  }
  static V zero() { return set1(0.0f); }
  static V fma(const V& a, const V& b, const V& c) {  // a * b + c
    V r;
    for (int k = 0; k < lanes; ++k) r.v[k] = a.v[k] * b.v[k] + c.v[k];
    return r;
  }
  static V mul(const V& a, const V& b) {
    V r;
    for (int k = 0; k < lanes; ++k) r.v[k] = a.v[k] * b.v[k];
    return r;
  }
  static V relu(const V& z) {  // max(z, +0)
    V r;
    for (int k = 0; k < lanes; ++k) r.v[k] = z.v[k] > 0.0f ? z.v[k] : 0.0f;
    return r;
  }
  static V leaky(const V& z, float slope) {
    V r;
    for (int k = 0; k < lanes; ++k) r.v[k] = z.v[k] > 0.0f ? z.v[k] : slope * z.v[k];
    return r;
  }
  /// d * leaky'(z), from the output h.
  static V leaky_back(const V& d, const V& h, float slope) {
    V r;
    for (int k = 0; k < lanes; ++k) r.v[k] = h.v[k] > 0.0f ? d.v[k] : d.v[k] * slope;
    return r;
  }
  static V sigmoid(const V& z) {
    V r;
    for (int k = 0; k < lanes; ++k) r.v[k] = 1.0f / (1.0f + std::exp(-z.v[k]));
    return r;
  }
  /// g (1 - g)
  static V sigmoid_grad(const V& g) {
    V r;
    for (int k = 0; k < lanes; ++k) r.v[k] = (1.0f - g.v[k]) * g.v[k];
    return r;
  }
  /// `lanes` points stored xyz xyz ... (any alignment) -> x, y, z (aligned); and back.
  static void deinterleave3(const float* p, float* x, float* y, float* z) {
    for (int k = 0; k < lanes; ++k) {
      x[k] = p[3 * k];
      y[k] = p[3 * k + 1];
      z[k] = p[3 * k + 2];
    }
  }
  static void interleave3(const float* x, const float* y, const float* z, float* p) {
    for (int k = 0; k < lanes; ++k) {
      p[3 * k] = x[k];
      p[3 * k + 1] = y[k];
      p[3 * k + 2] = z[k];
    }
  }
};

/// The degree-6 polynomial of exp on [-ln2/2, ln2/2] (Cephes' coefficients), x = n ln2 + r.
inline constexpr float kExpPoly[6] = {1.9875691500E-4f, 1.3981999507E-3f, 8.3334519073E-3f,
                                      4.1665795894E-2f, 1.6666665459E-1f, 5.0000001201E-1f};

#if defined(__AVX2__) && defined(__FMA__)
struct Avx2 {
  static constexpr int lanes = 8, groups = 2, unroll = 6;
  using V = __m256;
  static V load(const float* p) { return _mm256_load_ps(p); }
  static void store(float* p, V a) { _mm256_store_ps(p, a); }
  static V set1(float x) { return _mm256_set1_ps(x); }
  static V zero() { return _mm256_setzero_ps(); }
  static V fma(V a, V b, V c) { return _mm256_fmadd_ps(a, b, c); }
  static V mul(V a, V b) { return _mm256_mul_ps(a, b); }
  static V relu(V z) { return _mm256_max_ps(z, _mm256_setzero_ps()); }
  static V leaky(V z, float slope) { return _mm256_max_ps(z, _mm256_mul_ps(z, _mm256_set1_ps(slope))); }
  static V leaky_back(V d, V h, float slope) {
    const V neg = _mm256_cmp_ps(h, _mm256_setzero_ps(), _CMP_LE_OQ);
    return _mm256_blendv_ps(d, _mm256_mul_ps(d, _mm256_set1_ps(slope)), neg);
  }
  /// exp(x) for x in [-87, 88] (clamped there: 2^n stays a normal float), ~1 ulp.
  static V exp(V x) {
    x = _mm256_min_ps(_mm256_max_ps(x, _mm256_set1_ps(-87.0f)), _mm256_set1_ps(88.0f));
    const V n = _mm256_round_ps(_mm256_mul_ps(x, _mm256_set1_ps(1.44269504088896341f)),
                                _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    V r = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693359375f), x);
    r = _mm256_fnmadd_ps(n, _mm256_set1_ps(-2.12194440e-4f), r);
    V p = _mm256_set1_ps(kExpPoly[0]);
    for (int i = 1; i < 6; ++i) p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(kExpPoly[i]));
    const V e = _mm256_add_ps(_mm256_fmadd_ps(p, _mm256_mul_ps(r, r), r), _mm256_set1_ps(1.0f));
    const __m256i two_n = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(n), _mm256_set1_epi32(127)), 23);
    return _mm256_mul_ps(e, _mm256_castsi256_ps(two_n));
  }
  static V sigmoid(V z) {
    const V one = _mm256_set1_ps(1.0f);
    return _mm256_div_ps(one, _mm256_add_ps(one, exp(_mm256_sub_ps(_mm256_setzero_ps(), z))));
  }
  static V sigmoid_grad(V g) { return _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(1.0f), g), g); }

  // 8 points xyz xyz ... are three vectors; float 8s + l of them is component (8s + l) % 3 of
  // point (8s + l) / 3. Each component is one blend of the three and one lane permute.
  /// Bit l set where lane l of vector s holds component c.
  static constexpr int holds(int c, int s) {
    int m = 0;
    for (int l = 0; l < 8; ++l) m |= ((8 * s + l) % 3 == c) ? 1 << l : 0;
    return m;
  }
  template <int C>
  static V gather_component(V a, V b, V c) {
    const V t = _mm256_blend_ps(_mm256_blend_ps(a, b, holds(C, 1)), c, holds(C, 2));
    // point k of component C sits in lane (3k + C) % 8
    return _mm256_permutevar8x32_ps(t, _mm256_setr_epi32(C % 8, (3 + C) % 8, (6 + C) % 8, (9 + C) % 8, (12 + C) % 8,
                                                         (15 + C) % 8, (18 + C) % 8, (21 + C) % 8));
  }
  template <int C>
  static V spread_component(V x) {  // lane l <- point 3 (l - C) mod 8
    constexpr auto at = [](int l) { return ((3 * (l - C)) % 8 + 8) % 8; };
    return _mm256_permutevar8x32_ps(x, _mm256_setr_epi32(at(0), at(1), at(2), at(3), at(4), at(5), at(6), at(7)));
  }
  template <int S>
  static V merge_vector(V px, V py, V pz) {
    return _mm256_blend_ps(_mm256_blend_ps(px, py, holds(1, S)), pz, holds(2, S));
  }
  static void deinterleave3(const float* p, float* x, float* y, float* z) {
    const V a = _mm256_loadu_ps(p), b = _mm256_loadu_ps(p + 8), c = _mm256_loadu_ps(p + 16);
    _mm256_store_ps(x, gather_component<0>(a, b, c));
    _mm256_store_ps(y, gather_component<1>(a, b, c));
    _mm256_store_ps(z, gather_component<2>(a, b, c));
  }
  static void interleave3(const float* x, const float* y, const float* z, float* p) {
    const V px = spread_component<0>(_mm256_load_ps(x)), py = spread_component<1>(_mm256_load_ps(y)),
            pz = spread_component<2>(_mm256_load_ps(z));
    _mm256_storeu_ps(p, merge_vector<0>(px, py, pz));
    _mm256_storeu_ps(p + 8, merge_vector<1>(px, py, pz));
    _mm256_storeu_ps(p + 16, merge_vector<2>(px, py, pz));
  }
};
#endif

#if defined(__AVX512F__)
/// Lane indices of the two-source permutes between 16 points stored xyz xyz ... and the SoA
/// layout: float 3k + c of the three input vectors is lane k of component c.
struct PermuteTables {
  int first[3][16];   ///< from the first two vectors (index >= 16: the second)
  int second[3][16];  ///< keep lane (< 16) or take from the third vector (>= 16)
};
constexpr PermuteTables deinterleave_tables() {
  PermuteTables t{};
  for (int comp = 0; comp < 3; ++comp)
    for (int k = 0; k < 16; ++k) {
      const int at = 3 * k + comp;
      t.first[comp][k] = at < 32 ? at : 0;
      t.second[comp][k] = at < 32 ? k : 16 + (at - 32);
    }
  return t;
}
constexpr PermuteTables interleave_tables() {
  PermuteTables t{};
  for (int v = 0; v < 3; ++v)
    for (int l = 0; l < 16; ++l) {
      const int at = 16 * v + l, k = at / 3, comp = at % 3;
      t.first[v][l] = comp == 0 ? k : (comp == 1 ? 16 + k : 0);
      t.second[v][l] = comp == 2 ? 16 + k : l;
    }
  return t;
}

struct Avx512 {
  static constexpr int lanes = 16, groups = 3, unroll = 8;
  using V = __m512;
  static V load(const float* p) { return _mm512_load_ps(p); }
  static void store(float* p, V a) { _mm512_store_ps(p, a); }
  static V set1(float x) { return _mm512_set1_ps(x); }
  static V zero() { return _mm512_setzero_ps(); }
  static V fma(V a, V b, V c) { return _mm512_fmadd_ps(a, b, c); }
  static V mul(V a, V b) { return _mm512_mul_ps(a, b); }
  static V relu(V z) { return _mm512_max_ps(z, _mm512_setzero_ps()); }
  static V leaky(V z, float slope) {  // max(z, slope z) for slope in [0, 1)
    return _mm512_max_ps(z, _mm512_mul_ps(z, _mm512_set1_ps(slope)));
  }
  static V leaky_back(V d, V h, float slope) {
    const __mmask16 neg = _mm512_cmp_ps_mask(h, _mm512_setzero_ps(), _CMP_LE_OQ);
    return _mm512_mask_mul_ps(d, neg, d, _mm512_set1_ps(slope));
  }
  /// exp(x): x = n ln2 + r, exp(r) by the polynomial, times 2^n (scalef). ~1 ulp on the float range.
  static V exp(V x) {
    x = _mm512_min_ps(_mm512_max_ps(x, _mm512_set1_ps(-88.3762626647949f)), _mm512_set1_ps(88.3762626647949f));
    const V n = _mm512_roundscale_ps(_mm512_mul_ps(x, _mm512_set1_ps(1.44269504088896341f)),
                                     _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    V r = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693359375f), x);
    r = _mm512_fnmadd_ps(n, _mm512_set1_ps(-2.12194440e-4f), r);
    V p = _mm512_set1_ps(kExpPoly[0]);
    for (int i = 1; i < 6; ++i) p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(kExpPoly[i]));
    const V e = _mm512_add_ps(_mm512_fmadd_ps(p, _mm512_mul_ps(r, r), r), _mm512_set1_ps(1.0f));
    return _mm512_scalef_ps(e, n);
  }
  static V sigmoid(V z) {
    const V one = _mm512_set1_ps(1.0f);
    return _mm512_div_ps(one, _mm512_add_ps(one, exp(_mm512_sub_ps(_mm512_setzero_ps(), z))));
  }
  static V sigmoid_grad(V g) { return _mm512_mul_ps(_mm512_sub_ps(_mm512_set1_ps(1.0f), g), g); }

  static void deinterleave3(const float* p, float* x, float* y, float* z) {
    constexpr PermuteTables t = deinterleave_tables();
    const V a = _mm512_loadu_ps(p), b = _mm512_loadu_ps(p + 16), c = _mm512_loadu_ps(p + 32);
    float* out[3] = {x, y, z};
    for (int comp = 0; comp < 3; ++comp) {
      const V ab = _mm512_permutex2var_ps(a, _mm512_loadu_si512(t.first[comp]), b);
      _mm512_store_ps(out[comp], _mm512_permutex2var_ps(ab, _mm512_loadu_si512(t.second[comp]), c));
    }
  }
  static void interleave3(const float* x, const float* y, const float* z, float* p) {
    constexpr PermuteTables t = interleave_tables();
    const V vx = _mm512_load_ps(x), vy = _mm512_load_ps(y), vz = _mm512_load_ps(z);
    for (int v = 0; v < 3; ++v) {
      const V xy = _mm512_permutex2var_ps(vx, _mm512_loadu_si512(t.first[v]), vy);
      _mm512_storeu_ps(p + 16 * v, _mm512_permutex2var_ps(xy, _mm512_loadu_si512(t.second[v]), vz));
    }
  }
};
using Best = Avx512;
#elif defined(__AVX2__) && defined(__FMA__)
using Best = Avx2;
#else
using Best = Portable;
#endif

/// Proposals per block of backend B.
template <class B>
inline constexpr int block_size = int{B::lanes} * int{B::groups};

}  // namespace clutterest::nn::kernel
