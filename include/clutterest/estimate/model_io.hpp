#pragma once
// The architectures of the shipped prism-guided networks and writing them as one model file.

#include "clutterest/nn/layers.hpp"
#include "clutterest/nn/hyper_network.hpp"
#include "clutterest/nn/model_file.hpp"

#include <string>
#include <utility>
#include <vector>

#include "clutterest/core/error.hpp"

namespace clutterest {

/// Bumped whenever the network input of the prism-guided estimators changes (invalidates caches).
inline constexpr std::uint64_t kModelInputVersion = 1;

/// Shape network: prism points (xyz + visible flag) -> PointNet 64-128-256 -> trunk 256 ->
/// HyperPCR implicit 3-32-32-32-1.
inline nn::HyperNetworkArchitecture shape_architecture() {
  nn::HyperNetworkArchitecture a;
  a.encoder.in_channels = 4;
  a.encoder.widths = {64, 128, 256};
  a.trunk = {256};
  a.implicit.widths = {3, 32, 32, 32, 1};
  return a;
}

/// Scale network: the same input, a smaller encoder, implicit over scale factors.
inline nn::HyperNetworkArchitecture scale_architecture() {
  nn::HyperNetworkArchitecture a;
  a.encoder.in_channels = 4;
  a.encoder.widths = {32, 64, 128};
  a.trunk = {128};
  a.implicit.widths = {3, 32, 32, 32, 1};
  return a;
}

/// Metadata key/value that marks a model for the prism-guided estimators.
inline constexpr const char* kEstimatorKey = "estimator";
inline constexpr const char* kPrismGuided = "prism_guided";

/// The model file of both networks ("shape", "scale") with metadata (nn/model_file.hpp).
inline nn::ModelFile make_model_file(const nn::HyperNetwork& shape, const nn::HyperNetwork& scale,
                                     const std::vector<std::pair<std::string, std::string>>& extra = {}) {
  nn::ModelFile m;
  m.set_meta(kEstimatorKey, kPrismGuided);
  m.set_meta("input", "prism points: xyz (normalised; un-scaled for shape) + visible flag");
  m.set_meta("input_version", std::to_string(kModelInputVersion));
  for (const auto& [k, v] : extra) m.set_meta(k, v);
  m.networks.push_back(nn::make_record("shape", shape));
  m.networks.push_back(nn::make_record("scale", scale));
  return m;
}

inline void save_model(const std::string& path, const nn::HyperNetwork& shape, const nn::HyperNetwork& scale,
                       const std::vector<std::pair<std::string, std::string>>& extra = {}) {
  nn::save_model(path, make_model_file(shape, scale, extra));
}

/// The two networks of a prism-guided model file. Throws clutterest::Error when the file is
/// missing, corrupt, or not a prism-guided model.
struct PrismGuidedModel {
  nn::HyperNetwork shape, scale;
  nn::ModelFile file;
};
inline PrismGuidedModel load_prism_guided_model(const std::string& path) {
  PrismGuidedModel m;
  m.file = nn::load_model(path);
  CLUTTEREST_CHECK(
      m.file.meta(kEstimatorKey) == kPrismGuided,
      "model '" + path + "' is not a prism-guided model (metadata estimator = '" + m.file.meta(kEstimatorKey) + "')");
  CLUTTEREST_CHECK(m.file.meta("input_version") == std::to_string(kModelInputVersion),
                   "model '" + path + "' has input version " + m.file.meta("input_version") + ", this build expects " +
                       std::to_string(kModelInputVersion));
  m.shape = nn::load_network(m.file, "shape");
  m.scale = nn::load_network(m.file, "scale");
  CLUTTEREST_CHECK(m.shape.input_channels() == 4 && m.scale.input_channels() == 4,
                   "model '" + path + "': prism-guided networks take 4 input channels");
  return m;
}

}  // namespace clutterest
