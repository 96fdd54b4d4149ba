#pragma once
// The ImplicitFunction policy (docs/architecture.md): a field g: R^3 -> [0, 1] over query points
// (3D points for shape, 3D scale factors for scale), evaluated in batches.
//   f.evaluate(points, g)      g[i] = g(points.col(i))
//   f.gradient(points, g, dg)  also dg.col(i) = d g / d points.col(i)
// Outputs are resized to the batch; when they already have the right size nothing is allocated,
// which is what the proposal refiner relies on inside its iteration loop.
//
// An ImplicitSource makes the implicit of one object from the network input built from its
// partial cloud (channels x points): the hyper-network (HyperSource) or a fixed field for tests.

#include <concepts>

#include "clutterest/core/types.hpp"
#include "clutterest/nn/layers.hpp"

namespace clutterest {

template <class F>
concept ImplicitFunction = requires(const F f, const Cloud& points, Scalars& g, Cloud& dg) {
  f.evaluate(points, g);
  f.gradient(points, g, dg);
};

template <class S>
concept ImplicitSource = requires(const S s, const nn::Matrix& input) {
  { s.input_channels() } -> std::convertible_to<int>;
  { s.implicit_for(input) } -> ImplicitFunction;
};

/// Confidences of `f` at `points` (allocating convenience form).
template <ImplicitFunction F>
Scalars evaluate(const F& f, const Cloud& points) {
  Scalars g;
  f.evaluate(points, g);
  return g;
}

/// A source that returns the same implicit for every object (analytic fields in tests).
template <ImplicitFunction F>
struct FixedSource {
  F implicit;
  int channels = 3;
  int input_channels() const { return channels; }
  F implicit_for(const nn::Matrix&) const { return implicit; }
};

}  // namespace clutterest
