#include "clutterest_app/depth_segmenter.hpp"

#include "clutterest/pcl/segmentation.hpp"

namespace clutterest_app {

clutterest::InstanceMask PclSegmenter::operator()(const clutterest::Observation& obs) const {
  return clutterest::PclDepthSegmenter{}(obs);
}

}  // namespace clutterest_app
