// libFuzzer target: the Wavefront OBJ object loader.
#include "fuzz_targets_app.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return clutterest::fuzz::obj_reader(data, size);
}
