#pragma once
// Fused training pass of the implicit MLP of nn/implicit_mlp.hpp for the architectures of the
// refinement kernel (nn/implicit_kernel.hpp: 3 -> 32 x k -> 1): the logits of n queries, then,
// from dL/dlogit, dL/dparams accumulated in the flat parameter layout. It reuses that kernel's
// backends, its packed weights (scale folded into W) and its register-blocked dense_block.
//
// train_forward keeps every hidden layer's output of every 48-query block (structure of arrays;
// the 16-lane backends Portable, Avx2Pair, Avx512) in caller-owned buffers. train_backward then
// runs layer by layer over all blocks:
//   1. G_l = sum_q x_{l-1,q} (outer) dz_{l,q} (in x out), accumulated lane-wise (the queries are
//      the lanes) in a register tile of 16-float vectors over all blocks, then summed across the
//      lanes once per example;
//   2. with the scale folded (z = x (W diag s) + b): dW_ij = s_j G_ij, ds_j = sum_i W_ij G_ij,
//      db_j = sum_q dz_{j,q} (W, s unpacked);
//   3. dz_{l-1} = leaky'(.) * (dz_l (W diag s)^T), written over x_{l-1}: only after step 1 of
//      this layer consumed it.
// The padding lanes of the last block get dL/dlogit = 0, so every delta there is exactly 0 and
// they add exactly nothing to G and db.

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "clutterest/core/error.hpp"
#include "clutterest/nn/implicit_kernel.hpp"
#include "clutterest/nn/implicit_mlp.hpp"

namespace clutterest::nn::kernel {

/// The training layout: blocks of 3 vectors of 16 queries (the backends below all have 16 lanes).
inline constexpr int kLanes = 16, kGroups = 3, kBlock = kLanes * kGroups;

// ---- a backend for AVX2 targets ------------------------------------------------------------

#if defined(__AVX2__) && defined(__FMA__)
/// AVX2 + FMA in the training layout: one 16-float vector in two 8-float registers. Only the
/// primitives that dense_block and the training pass use (no sigmoid: the pass stops at the
/// logits). The refinement's Avx2 backend (nn/kernel_backends.hpp) has 8 lanes.
struct Avx2Pair {
  static constexpr int lanes = 16, groups = 3, unroll = 2;
  struct V {
    __m256 lo, hi;
  };
  static V load(const float* p) { return {_mm256_load_ps(p), _mm256_load_ps(p + 8)}; }
  static void store(float* p, const V& a) {
    _mm256_store_ps(p, a.lo);
    _mm256_store_ps(p + 8, a.hi);
  }
  static V set1(float x) { return {_mm256_set1_ps(x), _mm256_set1_ps(x)}; }
  static V zero() { return {_mm256_setzero_ps(), _mm256_setzero_ps()}; }
  static V fma(const V& a, const V& b, const V& c) {  // a * b + c
    return {_mm256_fmadd_ps(a.lo, b.lo, c.lo), _mm256_fmadd_ps(a.hi, b.hi, c.hi)};
  }
  static V mul(const V& a, const V& b) { return {_mm256_mul_ps(a.lo, b.lo), _mm256_mul_ps(a.hi, b.hi)}; }
  static V relu(const V& z) {
    return {_mm256_max_ps(z.lo, _mm256_setzero_ps()), _mm256_max_ps(z.hi, _mm256_setzero_ps())};
  }
  static V leaky(const V& z, float slope) {  // max(z, slope z) for slope in [0, 1)
    const __m256 s = _mm256_set1_ps(slope);
    return {_mm256_max_ps(z.lo, _mm256_mul_ps(z.lo, s)), _mm256_max_ps(z.hi, _mm256_mul_ps(z.hi, s))};
  }
  /// d * leaky'(z), from the output h (h > 0 exactly where z > 0).
  static V leaky_back(const V& d, const V& h, float slope) {
    const __m256 s = _mm256_set1_ps(slope), zero = _mm256_setzero_ps();
    auto half = [&](__m256 dd, __m256 hh) {
      return _mm256_blendv_ps(_mm256_mul_ps(dd, s), dd, _mm256_cmp_ps(hh, zero, _CMP_GT_OQ));
    };
    return {half(d.lo, h.lo), half(d.hi, h.hi)};
  }
};
#endif

/// The fastest training backend of this target.
#if defined(__AVX512F__)
using TrainBest = Avx512;
#elif defined(__AVX2__) && defined(__FMA__)
using TrainBest = Avx2Pair;
#else
using TrainBest = Portable;
#endif

/// Register tiles per backend: outputs per dense_block pass, and the G tile (inputs x outputs).
/// Avx512 has 32 vector registers: 8 x 3 dense accumulators, a 4 x 4 G tile (16 accumulators,
/// 4 + 1 loaded rows). A 16-float vector in two 8-float registers of 16 (Avx2; Portable on a
/// target without AVX-512): 2 x 3 and 2 x 2 accumulator vectors (on this project's AVX2 machine,
/// dense tiles of 1, 2, 4 and G tiles of 2 x 2, 2 x 4, 1 x 4, 4 x 2 were within the noise of a
/// loaded machine; 4 dense outputs were slower).
template <class B>
struct TrainTiles {
  static constexpr int dense = 8, gi = 4, gj = 4;
};
#if !defined(__AVX512F__)
template <>
struct TrainTiles<Portable> {
  static constexpr int dense = 2, gi = 2, gj = 2;
};
#endif
#if defined(__AVX2__) && defined(__FMA__)
template <>
struct TrainTiles<Avx2Pair> {
  static constexpr int dense = 2, gi = 2, gj = 2;
};
#endif

namespace detail {

/// Floats at a 64-byte aligned address (the Avx512 backend's aligned loads); grows only.
struct AlignedFloats {
  std::vector<float> raw;
  void reserve(std::size_t n) {
    if (raw.size() < n + 16) raw.resize(n + 16);
  }
  float* data() {
    const auto a = reinterpret_cast<std::uintptr_t>(raw.data());
    return reinterpret_cast<float*>((a + 63) & ~static_cast<std::uintptr_t>(63));
  }
};

/// Offset of W_l in the flat parameters of 3 -> 32 x hidden -> 1 (ImplicitArchitecture::w_offset).
inline Eigen::Index train_w_offset(int l) {
  constexpr Eigen::Index first = (3 + 2) * kHidden, mid = (kHidden + 2) * kHidden;
  return l == 0 ? 0 : first + (l - 1) * mid;
}

/// Sum of the lanes of v, in lane order.
template <class B>
inline float lane_sum(const typename B::V& v) {
  alignas(64) float t[kLanes];
  B::store(t, v);
  float s = 0.0f;
  for (int k = 0; k < kLanes; ++k) s += t[k];
  return s;
}

/// G[i * OUT + j] = sum over nb blocks and their lanes of x_i dz_j. Block b's row r of x is at
/// x + b * xs + r * kBlock, of dz at d + b * ds + r * kBlock. One I x J tile of accumulator
/// vectors stays in registers over all blocks.
template <class B, int IN, int OUT, int I, int J>
inline void outer_sum(const float* x, std::size_t xs, const float* d, std::size_t ds, int nb, float* G) {
  static_assert(IN % I == 0 && OUT % J == 0, "the G tile must divide the layer");
  using V = typename B::V;
  for (int i0 = 0; i0 < IN; i0 += I)
    for (int j0 = 0; j0 < OUT; j0 += J) {
      V acc[I][J];
#pragma GCC unroll 8
      for (int i = 0; i < I; ++i)
#pragma GCC unroll 8
        for (int j = 0; j < J; ++j) acc[i][j] = B::zero();
      for (int b = 0; b < nb; ++b) {
        const float* xb = x + static_cast<std::size_t>(b) * xs + i0 * kBlock;
        const float* db = d + static_cast<std::size_t>(b) * ds + j0 * kBlock;
#pragma GCC unroll 4
        for (int p = 0; p < kGroups; ++p) {
          V dv[J];
#pragma GCC unroll 8
          for (int j = 0; j < J; ++j) dv[j] = B::load(db + j * kBlock + p * kLanes);
#pragma GCC unroll 8
          for (int i = 0; i < I; ++i) {
            const V xv = B::load(xb + i * kBlock + p * kLanes);
#pragma GCC unroll 8
            for (int j = 0; j < J; ++j) acc[i][j] = B::fma(xv, dv[j], acc[i][j]);
          }
        }
      }
      for (int i = 0; i < I; ++i)
        for (int j = 0; j < J; ++j) G[(i0 + i) * OUT + j0 + j] = lane_sum<B>(acc[i][j]);
    }
}

/// out[j] = sum over nb blocks and their lanes of dz_j (rows as in outer_sum).
template <class B, int OUT>
inline void row_sums(const float* d, std::size_t ds, int nb, float* out) {
  using V = typename B::V;
  const V one = B::set1(1.0f);
  for (int j = 0; j < OUT; ++j) {
    V acc = B::zero();
    for (int b = 0; b < nb; ++b)
      for (int p = 0; p < kGroups; ++p)
        acc = B::fma(B::load(d + static_cast<std::size_t>(b) * ds + j * kBlock + p * kLanes), one, acc);
    out[j] = lane_sum<B>(acc);
  }
}

/// dparams of layer l (in x out, W at w_off) += the gradient from G and db (header comment, 2).
inline void add_layer_gradient(const float* params, float* dparams, Eigen::Index w_off, int in, int out, const float* G,
                               const float* db) {
  const float* W = params + w_off;
  const float* s = W + in * out;
  float* dW = dparams + w_off;
  float* ds = dW + in * out;
  float* dbias = ds + out;
  for (int j = 0; j < out; ++j) {
    float sj = 0.0f;
    for (int i = 0; i < in; ++i) {
      dW[i * out + j] += s[j] * G[i * out + j];
      sj += W[i * out + j] * G[i * out + j];
    }
    ds[j] += sj;
    dbias[j] += db[j];
  }
}

}  // namespace detail

/// Working memory of train_forward and train_backward, owned by the caller and reused: sized by
/// the first call, it allocates again only for more queries or hidden layers.
struct TrainKernelBuffers {
  Eigen::Index queries = 0;                  ///< n of the last train_forward (0: none yet)
  int blocks = 0;                            ///< ceil(n / kBlock)
  int hidden = 0;                            ///< hidden layers of the last train_forward
  bool activations = false;                  ///< acts holds the last train_forward's outputs (not yet deltas)
  detail::AlignedFloats xs;                  ///< blocks x [3 x kBlock]: the queries, SoA, zero padded
  detail::AlignedFloats acts;                ///< hidden x blocks x [32 x kBlock]: outputs, then deltas
  detail::AlignedFloats dz;                  ///< blocks x kBlock: dL/dlogit, zero padded
  std::array<float, kHidden * kHidden> G{};  ///< one layer's G
  std::array<float, kHidden> db{};           ///< one layer's sum of deltas

  float* x_block(int b) { return xs.data() + static_cast<std::size_t>(b) * 3 * kBlock; }
  float* act(int l, int b) {
    return acts.data() +
           (static_cast<std::size_t>(l) * static_cast<std::size_t>(blocks) + static_cast<std::size_t>(b)) * kHidden *
               kBlock;
  }
};

/// Logits (n) of the packed network for n queries (3 x n, column-major like Cloud); keeps the
/// activations in `w` for train_backward.
template <class B>
inline void train_forward(const PackedImplicit& k, const float* queries, Eigen::Index n, TrainKernelBuffers& w,
                          float* logits) {
  using V = typename B::V;
  static_assert(B::lanes == kLanes && B::groups == kGroups, "train_forward: a backend of the training layout");
  constexpr int H = kHidden;
  constexpr int J = TrainTiles<B>::dense;
  const std::size_t mid = static_cast<std::size_t>(k.hidden - 1);
  CLUTTEREST_CHECK(k.hidden >= 1 && k.hidden <= kMaxHidden && k.w_first.size() == 3 * H && k.b_first.size() == H &&
                       k.w_mid.size() == mid * H * H && k.b_mid.size() == mid * H && k.w_last.size() == H,
                   "train_forward: the packed network is not a 3 -> 32 x k -> 1 implicit");
  CLUTTEREST_CHECK(n > 0, "train_forward: no queries (n = " + std::to_string(n) + ")");
  CLUTTEREST_CHECK(queries != nullptr && logits != nullptr, "train_forward: null queries or logits");
  const Eigen::Index blocks = (n + kBlock - 1) / kBlock;
  CLUTTEREST_CHECK(blocks <= (Eigen::Index{1} << 24), "train_forward: too many queries");
  w.queries = n;
  w.activations = true;
  w.blocks = static_cast<int>(blocks);
  w.hidden = k.hidden;
  const std::size_t nb = static_cast<std::size_t>(blocks);
  w.xs.reserve(nb * 3 * kBlock);
  w.acts.reserve(static_cast<std::size_t>(k.hidden) * nb * H * kBlock);
  w.dz.reserve(nb * kBlock);
  const int last = k.hidden - 1;
  const float slope = k.slope;
  for (int b = 0; b < w.blocks; ++b) {
    const Eigen::Index begin = static_cast<Eigen::Index>(b) * kBlock;
    const int m = static_cast<int>(std::min<Eigen::Index>(kBlock, n - begin));
    float* xs = w.x_block(b);
    const float* src = queries + 3 * begin;
    for (int q = 0; q < m; ++q)
      for (int c = 0; c < 3; ++c) xs[c * kBlock + q] = src[3 * q + c];
    for (int q = m; q < kBlock; ++q)
      for (int c = 0; c < 3; ++c) xs[c * kBlock + q] = 0.0f;
    V z[kGroups];
    for (int p = 0; p < kGroups; ++p) z[p] = B::set1(k.b_last);
    // LeakyReLU and store; the last hidden layer also accumulates the output unit (32 -> 1).
    auto epilogue = [&](int l) {
      return [&, l](int c, V(&acc)[J][kGroups]) {
        float* out = w.act(l, b);
        for (int j = 0; j < J; ++j)
          for (int p = 0; p < kGroups; ++p) {
            const V h = B::leaky(acc[j][p], slope);
            B::store(out + (c + j) * kBlock + p * kLanes, h);
            if (l == last) z[p] = B::fma(h, B::set1(k.w_last[static_cast<std::size_t>(c + j)]), z[p]);
          }
      };
    };
    dense_block<B, 3, H, J>(k.w_first.data(), k.b_first.data(), xs, epilogue(0));
    for (int l = 1; l <= last; ++l)
      dense_block<B, H, H, J>(k.w_mid.data() + (l - 1) * H * H, k.b_mid.data() + (l - 1) * H, w.act(l - 1, b),
                              epilogue(l));
    alignas(64) float zs[kBlock];
    for (int p = 0; p < kGroups; ++p) B::store(zs + p * kLanes, z[p]);
    std::copy(zs, zs + m, logits + begin);
  }
}

/// Accumulates into dparams (flat layout) dL/dparams for dL/dlogit of the n queries of the last
/// train_forward with the same packed network; params are its unpacked parameters. Once per
/// train_forward: it overwrites the activations with deltas.
template <class B>
inline void train_backward(const PackedImplicit& k, const float* params, const float* dlogit, Eigen::Index n,
                           TrainKernelBuffers& w, float* dparams) {
  using V = typename B::V;
  static_assert(B::lanes == kLanes && B::groups == kGroups, "train_backward: a backend of the training layout");
  constexpr int H = kHidden;
  constexpr int J = TrainTiles<B>::dense, GI = TrainTiles<B>::gi, GJ = TrainTiles<B>::gj;
  CLUTTEREST_CHECK(w.queries > 0 && w.hidden >= 1,
                   "train_backward: the buffers hold no forward pass (call train_forward first)");
  CLUTTEREST_CHECK(n == w.queries, "train_backward: " + std::to_string(n) +
                                       " logit gradients for a forward pass over " + std::to_string(w.queries) +
                                       " queries");
  CLUTTEREST_CHECK(w.activations,
                   "train_backward: an earlier train_backward consumed the activations (call train_forward again)");
  CLUTTEREST_CHECK(
      k.hidden == w.hidden && k.w_last.size() == H && k.wt_mid.size() == static_cast<std::size_t>(k.hidden - 1) * H * H,
      "train_backward: the packed network is not the one of the forward pass");
  CLUTTEREST_CHECK(params != nullptr && dlogit != nullptr && dparams != nullptr,
                   "train_backward: null parameters, gradient or output");
  w.activations = false;  // the deltas overwrite them below
  const int nb = w.blocks, last = k.hidden - 1;
  const float slope = k.slope;
  constexpr std::size_t act_stride = static_cast<std::size_t>(H) * kBlock;
  float* dzo = w.dz.data();
  std::copy(dlogit, dlogit + n, dzo);
  std::fill(dzo + n, dzo + static_cast<std::size_t>(nb) * kBlock, 0.0f);
  float* G = w.G.data();
  float* db = w.db.data();

  // Output unit (32 -> 1): its G from the last hidden output, then the delta into that output.
  detail::outer_sum<B, H, 1, 2 * GI, 1>(w.act(last, 0), act_stride, dzo, kBlock, nb, G);
  detail::row_sums<B, 1>(dzo, kBlock, nb, db);
  detail::add_layer_gradient(params, dparams, detail::train_w_offset(k.hidden), H, 1, G, db);
  for (int b = 0; b < nb; ++b) {
    float* h = w.act(last, b);
    for (int i = 0; i < H; ++i) {
      const V wi = B::set1(k.w_last[static_cast<std::size_t>(i)]);
      for (int p = 0; p < kGroups; ++p) {
        float* at = h + i * kBlock + p * kLanes;
        const V d = B::mul(B::load(dzo + b * kBlock + p * kLanes), wi);
        B::store(at, B::leaky_back(d, B::load(at), slope));
      }
    }
  }
  // Hidden layers l = last .. 1 (32 -> 32): G, then the delta into the layer below, in place.
  for (int l = last; l >= 1; --l) {
    detail::outer_sum<B, H, H, GI, GJ>(w.act(l - 1, 0), act_stride, w.act(l, 0), act_stride, nb, G);
    detail::row_sums<B, H>(w.act(l, 0), act_stride, nb, db);
    detail::add_layer_gradient(params, dparams, detail::train_w_offset(l), H, H, G, db);
    const float* wt = k.wt_mid.data() + static_cast<std::size_t>(l - 1) * H * H;
    for (int b = 0; b < nb; ++b) {
      float* below = w.act(l - 1, b);
      dense_block<B, H, H, J>(wt, nullptr, w.act(l, b), [&](int c, V(&acc)[J][kGroups]) {
        for (int j = 0; j < J; ++j)
          for (int p = 0; p < kGroups; ++p) {
            float* at = below + (c + j) * kBlock + p * kLanes;
            B::store(at, B::leaky_back(acc[j][p], B::load(at), slope));
          }
      });
    }
  }
  // First layer (3 -> 32): G from the queries; no gradient to the inputs.
  detail::outer_sum<B, 3, H, 3, GJ>(w.x_block(0), 3 * kBlock, w.act(0, 0), act_stride, nb, G);
  detail::row_sums<B, H>(w.act(0, 0), act_stride, nb, db);
  detail::add_layer_gradient(params, dparams, 0, 3, H, G, db);
}

}  // namespace clutterest::nn::kernel
