#pragma once
// Fused evaluation kernel of the implicit MLP (work in progress: not yet enabled).

#include <Eigen/Core>

#include "clutterest/nn/implicit_mlp.hpp"

namespace clutterest::nn::kernel {

inline bool supports(const ImplicitArchitecture&) { return false; }

struct PackedImplicit {
  PackedImplicit(const ImplicitArchitecture&, const float*) {}
};
struct Best {};
template <class B>
void run(const PackedImplicit&, const float*, Eigen::Index, float*, float*) {}

}  // namespace clutterest::nn::kernel
