// The libFuzzer entry point of one harness, chosen at compile time (VOXPLORE_FUZZ_HARNESS).
#include "fuzz/harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return voxplore::fuzz::VOXPLORE_FUZZ_HARNESS(data, size);
}
