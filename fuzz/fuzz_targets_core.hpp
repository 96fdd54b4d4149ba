#pragma once
// Fuzz bodies for core readers (the model file). Shared by the libFuzzer targets and the
// regression test.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "clutterest/nn/model_file.hpp"

namespace clutterest::fuzz {

/// Wraps `payload` in a valid header and checksum, so the fuzzer reaches the parser behind them.
inline std::vector<std::uint8_t> framed_model(const std::uint8_t* payload, std::size_t size) {
  std::vector<std::uint8_t> b(nn::kModelMagic, nn::kModelMagic + 8);
  auto put = [&b](std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  put(nn::kModelVersion, 4);
  put(0, 4);
  put(size, 8);
  b.insert(b.end(), payload, payload + size);
  put(nn::fnv1a64(b.data(), b.size()), 8);
  return b;
}

/// Parses the bytes as a model file, raw (first byte even) or framed with a valid header and
/// checksum (first byte odd), and builds every network it holds. Accepting or throwing
/// clutterest::Error are the only allowed outcomes.
inline int model_reader(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::vector<std::uint8_t> bytes =
      (data[0] & 1) ? framed_model(data + 1, size - 1) : std::vector<std::uint8_t>(data + 1, data + size);
  try {
    const nn::ModelFile m = nn::parse_model(bytes, "fuzzed model");
    for (const auto& rec : m.networks) {
      try {
        (void)nn::network_from_record(rec);
      } catch (const Error&) {}
    }
  } catch (const Error&) {}
  return 0;
}

}  // namespace clutterest::fuzz

#include <cstring>
#include <memory>

#include "clutterest/estimate/scale_estimator.hpp"
#include "clutterest/estimate/shape_estimator.hpp"
#include "clutterest/geometry/object_frame.hpp"

namespace clutterest::fuzz {

/// A small random-weight hyper-network (the loader and the weights are not under test here).
inline std::shared_ptr<const nn::HyperNetwork> fuzz_network(int in_channels) {
  nn::HyperNetworkArchitecture a;
  a.encoder.in_channels = in_channels;
  a.encoder.widths = {16, 16};
  a.trunk = {16};
  return std::make_shared<const nn::HyperNetwork>(a, 7);
}

/// Feeds arbitrary floats (x, y, z triples) to the object frame, the scale estimator and the
/// shape estimator. Accepting or throwing clutterest::Error are the only allowed outcomes; an
/// accepted estimate must be finite with uncertainties in [0, 1].
inline int shape_estimation(const std::uint8_t* data, std::size_t size) {
  const std::size_t n = size / 12;
  Cloud partial(3, static_cast<Eigen::Index>(n));
  if (n > 0) std::memcpy(partial.data(), data, n * 12);
  static const auto shape_net = fuzz_network(3);
  ScaleEstimator<> scale_est{HyperSource(shape_net)};
  ShapeEstimator<> shape_est{HyperSource(shape_net)};
  scale_est.refiner.settings.proposals = 64;
  scale_est.refiner.settings.iterations = 3;
  shape_est.refiner.settings.proposals = 128;
  shape_est.refiner.settings.iterations = 3;
  try {
    const ObjectFrame frame = object_frame(partial);
    const ScaleEstimate s = scale_est.estimate(partial, frame, 1);
    if (!s.factors.allFinite() || !(s.uncertainty >= 0.0f && s.uncertainty <= 1.0f)) __builtin_trap();
    const ShapeEstimate e = shape_est.estimate(partial, frame, s, 2);
    if (!e.points.allFinite() || e.uncertainty.size() != e.points.cols()) __builtin_trap();
    for (Eigen::Index i = 0; i < e.uncertainty.size(); ++i)
      if (!(e.uncertainty[i] >= 0.0f && e.uncertainty[i] <= 1.0f)) __builtin_trap();
  } catch (const Error&) {}
  return 0;
}

}  // namespace clutterest::fuzz
