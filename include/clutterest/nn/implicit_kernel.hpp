#pragma once
// Fused evaluation kernel of the implicit MLP of nn/implicit_mlp.hpp for the HyperPCR shape
// 3 -> 32 -> ... -> 32 -> 1: confidences g and, optionally, dg/dx for a batch of points.
//
// Layout: proposals are processed in blocks of lanes x groups of the backend (nn/kernel_backends.hpp;
// AVX-512: 16 x 3 = 48 proposals), structure of arrays, one SIMD register holding one hidden unit
// of `lanes` proposals. Every activation of a block stays in a stack buffer (32 x 48 floats = 6 KiB
// per layer) that lives in L1; weights are broadcast from a per-object packed copy in which the
// scale s is folded into W ((x W) * s = x (W diag(s))). Each dense layer is a register-blocked
// product: `unroll` output units x `groups` proposal registers of accumulators (AVX-512: 24, 11
// loads per 24 FMAs; AVX2: 12, 7 loads per 12 FMAs). The backward pass for dg/dx
// reuses the forward buffers in place: the same product with the transposed packed weights and
// the LeakyReLU derivative taken from the stored outputs (h > 0 exactly where z > 0).
//
// FLOPs per point: forward 2 (3*32 + 32*32 + 32*32 + 32) = 4352, backward to the input the same
// again: 8704 per proposal-iteration (activations, scale and bias not counted).

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/nn/implicit_mlp.hpp"
#include "clutterest/nn/kernel_backends.hpp"

namespace clutterest::nn::kernel {

inline constexpr int kHidden = 32;    ///< hidden width the kernel is built for
inline constexpr int kMaxHidden = 8;  ///< at most this many hidden layers

/// True when the architecture is 3 -> 32 x k -> 1 (1 <= k <= kMaxHidden).
inline bool supports(const ImplicitArchitecture& a) {
  const int L = a.layers();
  if (L < 2 || L - 1 > kMaxHidden) return false;
  if (a.widths.front() != 3 || a.widths.back() != 1) return false;
  for (int l = 1; l < L; ++l)
    if (a.widths[static_cast<std::size_t>(l)] != kHidden) return false;
  return true;
}

/// Per-object weights repacked for the kernel (scale folded into W, transposes for backward).
struct PackedImplicit {
  int hidden = 0;  ///< number of hidden layers (outputs of width 32)
  float slope = 0.2f;
  std::vector<float> w_first, b_first, wt_first;  ///< 3 x 32 (i-major), 32, 32 x 3 (j-major)
  std::vector<float> w_mid, b_mid, wt_mid;        ///< (hidden - 1) x [32 x 32], x [32], x [32 x 32]
  std::vector<float> w_last;                      ///< 32
  float b_last = 0.0f;

  PackedImplicit(const ImplicitArchitecture& a, const float* p);
};

/// Repacks `k` for the parameters p (flat layout of implicit_mlp.hpp) of architecture a into its
/// existing storage: the same values as PackedImplicit(a, p), and no allocation once k has held
/// a network with as many hidden layers.
CLUTTEREST_INLINE void repack(PackedImplicit& k, const ImplicitArchitecture& a, const float* p)
#if CLUTTEREST_DEFINE
{
  CLUTTEREST_CHECK(supports(a), "implicit kernel: unsupported architecture (3 -> 32 x k -> 1, k <= " +
                                    std::to_string(kMaxHidden) + ")");
  CLUTTEREST_CHECK(a.leaky_slope >= 0.0f && a.leaky_slope < 1.0f, "implicit kernel: leaky slope must be in [0, 1)");
  CLUTTEREST_CHECK(p != nullptr, "implicit kernel: no parameters");
  constexpr int H = kHidden;
  k.hidden = a.layers() - 1;
  k.slope = a.leaky_slope;
  // w[i * out + j] = W_ij s_j, wt[j * in + i] the same, b[j] = b_j (the PackedImplicit layout).
  auto fold = [&](int l, float* w, float* wt, float* b) {
    const int in = a.in(l), out = a.out(l);
    const float* W = p + a.w_offset(l);
    const float* s = p + a.s_offset(l);
    const float* bb = p + a.b_offset(l);
    for (int i = 0; i < in; ++i)
      for (int j = 0; j < out; ++j) {
        const float v = W[i * out + j] * s[j];
        w[i * out + j] = v;
        if (wt) wt[j * in + i] = v;
      }
    for (int j = 0; j < out; ++j) b[j] = bb[j];
  };
  const std::size_t mid = static_cast<std::size_t>(k.hidden - 1);
  k.w_first.resize(3 * H);
  k.wt_first.resize(3 * H);
  k.b_first.resize(H);
  k.w_mid.resize(mid * H * H);
  k.wt_mid.resize(mid * H * H);
  k.b_mid.resize(mid * H);
  k.w_last.resize(H);
  fold(0, k.w_first.data(), k.wt_first.data(), k.b_first.data());
  for (int l = 1; l < k.hidden; ++l) {
    const std::size_t o = static_cast<std::size_t>(l - 1);
    fold(l, k.w_mid.data() + o * H * H, k.wt_mid.data() + o * H * H, k.b_mid.data() + o * H);
  }
  fold(k.hidden, k.w_last.data(), nullptr, &k.b_last);
}
#else
    ;
#endif

inline PackedImplicit::PackedImplicit(const ImplicitArchitecture& a, const float* p) { repack(*this, a, p); }

// ---- the kernel ----------------------------------------------------------------------------

/// Outputs c .. c + J - 1 of out[j] = sum_i M[i * OUT + j] * in[i] (+ bias[j]) for a block of
/// B::groups vectors, held in registers; epi(c, acc) consumes them.
template <class B, int IN, int OUT, int J, class Epi>
inline void dense_chunk(int c, const float* M, const float* bias, const float* in, Epi& epi) {
  using V = typename B::V;
  constexpr int kLanes = B::lanes, kGroups = B::groups, kBlock = block_size<B>;
  V acc[J][kGroups];
#pragma GCC unroll 16
  for (int j = 0; j < J; ++j) {
    const V b0 = bias ? B::set1(bias[c + j]) : B::zero();
#pragma GCC unroll 4
    for (int p = 0; p < kGroups; ++p) acc[j][p] = b0;
  }
  for (int i = 0; i < IN; ++i) {
    V x[kGroups];
#pragma GCC unroll 4
    for (int p = 0; p < kGroups; ++p) x[p] = B::load(in + i * kBlock + p * kLanes);
    const float* row = M + i * OUT + c;
#pragma GCC unroll 16
    for (int j = 0; j < J; ++j) {
      const V w = B::set1(row[j]);
#pragma GCC unroll 4
      for (int p = 0; p < kGroups; ++p) acc[j][p] = B::fma(x[p], w, acc[j][p]);
    }
  }
  epi(c, acc);
}

/// The whole layer: chunks of J outputs, then one chunk of the remaining OUT % J.
template <class B, int IN, int OUT, int J, class Epi>
inline void dense_block(const float* M, const float* bias, const float* in, Epi&& epi) {
  constexpr int full = OUT / J * J;
  for (int c = 0; c < full; c += J) dense_chunk<B, IN, OUT, J>(c, M, bias, in, epi);
  if constexpr (full < OUT) dense_chunk<B, IN, OUT, OUT - full>(full, M, bias, in, epi);
}

/// Number of outputs in an accumulator array acc[J][groups] of an epilogue.
template <class A>
inline constexpr int chunk_outputs = static_cast<int>(std::extent_v<std::remove_reference_t<A>>);

/// One block (b = block_size<B>): xs (3 x b, SoA) -> g (b) and, when dxs is non-null, dg/dx (3 x b).
template <class B>
inline void run_block(const PackedImplicit& k, const float* xs, float* gs, float* dxs) {
  using V = typename B::V;
  constexpr int kLanes = B::lanes, kGroups = B::groups, kBlock = block_size<B>;
  constexpr int H = kHidden;
  constexpr int J = B::unroll;
  alignas(64) float buf[kMaxHidden * H * kBlock];
  auto layer = [&](int l) { return buf + l * H * kBlock; };
  const float slope = k.slope;
  const int last = k.hidden - 1;
  V z[kGroups];
  for (int p = 0; p < kGroups; ++p) z[p] = B::set1(k.b_last);

  // Epilogue of a hidden layer: LeakyReLU, store; the last hidden layer also accumulates the
  // output unit (32 -> 1) while its values are in registers.
  auto hidden_epilogue = [&](int l) {
    return [&, l](int c, auto& acc) {
      float* out = layer(l);
      for (int j = 0; j < chunk_outputs<decltype(acc)>; ++j)
        for (int p = 0; p < kGroups; ++p) {
          const V h = B::leaky(acc[j][p], slope);
          B::store(out + (c + j) * kBlock + p * kLanes, h);
          if (l == last) z[p] = B::fma(h, B::set1(k.w_last[static_cast<std::size_t>(c + j)]), z[p]);
        }
    };
  };
  dense_block<B, 3, H, J>(k.w_first.data(), k.b_first.data(), xs, hidden_epilogue(0));
  for (int l = 1; l <= last; ++l)
    dense_block<B, H, H, J>(k.w_mid.data() + (l - 1) * H * H, k.b_mid.data() + (l - 1) * H, layer(l - 1),
                            hidden_epilogue(l));
  V dz[kGroups];
  for (int p = 0; p < kGroups; ++p) {
    const V g = B::sigmoid(z[p]);
    B::store(gs + p * kLanes, g);
    dz[p] = B::sigmoid_grad(g);  // dg/dz of the output unit
  }
  if (!dxs) return;

  // Backward to the input. Deltas overwrite the activations they are derived from.
  {
    float* h = layer(last);
    for (int i = 0; i < H; ++i) {
      const V w = B::set1(k.w_last[static_cast<std::size_t>(i)]);
      for (int p = 0; p < kGroups; ++p) {
        float* at = h + i * kBlock + p * kLanes;
        B::store(at, B::leaky_back(B::mul(dz[p], w), B::load(at), slope));
      }
    }
  }
  for (int l = last; l >= 1; --l) {
    float* below = layer(l - 1);
    dense_block<B, H, H, J>(k.wt_mid.data() + (l - 1) * H * H, nullptr, layer(l), [&](int c, auto& acc) {
      for (int j = 0; j < chunk_outputs<decltype(acc)>; ++j)
        for (int p = 0; p < kGroups; ++p) {
          float* at = below + (c + j) * kBlock + p * kLanes;
          B::store(at, B::leaky_back(acc[j][p], B::load(at), slope));
        }
    });
  }
  dense_block<B, H, 3, 3>(k.wt_first.data(), nullptr, layer(0), [&](int, auto& acc) {
    for (int j = 0; j < 3; ++j)
      for (int p = 0; p < kGroups; ++p) B::store(dxs + j * kBlock + p * kLanes, acc[j][p]);
  });
}

/// g (n) and optionally dg/dx (3 x n, column-major like Cloud) for n points (3 x n, column-major).
template <class B>
inline void run(const PackedImplicit& k, const float* points, Eigen::Index n, float* g, float* dg) {
  constexpr int kLanes = B::lanes, kGroups = B::groups, kBlock = block_size<B>;
  alignas(64) float xs[3 * kBlock];
  alignas(64) float gs[kBlock];
  alignas(64) float dxs[3 * kBlock];
  for (Eigen::Index begin = 0; begin < n; begin += kBlock) {
    const int m = static_cast<int>(std::min<Eigen::Index>(kBlock, n - begin));
    const float* src = points + 3 * begin;
    if (m == kBlock) {
      for (int p = 0; p < kGroups; ++p)
        B::deinterleave3(src + 3 * kLanes * p, xs + p * kLanes, xs + kBlock + p * kLanes, xs + 2 * kBlock + p * kLanes);
    } else {
      for (int q = 0; q < m; ++q)
        for (int c = 0; c < 3; ++c) xs[c * kBlock + q] = src[3 * q + c];
      for (int q = m; q < kBlock; ++q)
        for (int c = 0; c < 3; ++c) xs[c * kBlock + q] = 0.0f;
    }
    run_block<B>(k, xs, gs, dg ? dxs : nullptr);
    std::copy(gs, gs + m, g + begin);
    if (!dg) continue;
    float* dst = dg + 3 * begin;
    if (m == kBlock) {
      for (int p = 0; p < kGroups; ++p)
        B::interleave3(dxs + p * kLanes, dxs + kBlock + p * kLanes, dxs + 2 * kBlock + p * kLanes,
                       dst + 3 * kLanes * p);
    } else {
      for (int q = 0; q < m; ++q)
        for (int c = 0; c < 3; ++c) dst[3 * q + c] = dxs[c * kBlock + q];
    }
  }
}

}  // namespace clutterest::nn::kernel
