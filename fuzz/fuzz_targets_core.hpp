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
      } catch (const Error&) {
      }
    }
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace clutterest::fuzz
