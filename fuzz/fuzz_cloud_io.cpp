// libFuzzer target: PLY and PCD readers of the PCL adapter.
#include "fuzz_targets_pcl.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return clutterest::fuzz::cloud_readers(data, size);
}
