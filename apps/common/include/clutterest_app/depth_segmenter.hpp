#pragma once
// The programs' segmenter from depth alone: clutterest::PclDepthSegmenter (pcl/segmentation.hpp)
// at its default settings, compiled once in clutterest_app (depth_segmenter.cpp). Its PCL
// templates (normals, region growing, LCCP, RANSAC) cost every unit that includes them about 15 s
// of CPU; programs that only run it include this header instead.

#include "clutterest/sensing/observation.hpp"
#include "clutterest/sensing/segmenter.hpp"

namespace clutterest_app {

struct PclSegmenter {
  /// PclDepthSegmenter{}(obs): the instance mask of `obs` computed from its depth alone.
  clutterest::InstanceMask operator()(const clutterest::Observation& obs) const;
};
static_assert(clutterest::Segmenter<PclSegmenter>);

}  // namespace clutterest_app
