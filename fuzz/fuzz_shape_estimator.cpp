// libFuzzer target: object frame, scale and shape estimation fed arbitrary float arrays.
#include "fuzz_targets_core.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return clutterest::fuzz::shape_estimation(data, size);
}
