// Precompiled: Eigen (cmake/pch/eigen_only.hpp) and nanoflann, which every core header builds on.
#pragma once
#include "eigen_only.hpp"
#include <nanoflann.hpp>
