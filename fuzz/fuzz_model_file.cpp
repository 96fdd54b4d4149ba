// libFuzzer target: the model-file loader (header, checksum, payload, network records).
#include "fuzz_targets_core.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return clutterest::fuzz::model_reader(data, size);
}
