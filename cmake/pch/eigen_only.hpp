// Precompiled for the header check: Eigen alone. Every core header reaches Eigen through
// core/types.hpp anyway, so this hides no missing include of ours; the standard headers are not
// in it beyond what Eigen itself includes, so a header that forgets one still fails on its own.
#pragma once
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
