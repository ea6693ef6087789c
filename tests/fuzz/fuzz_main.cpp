// libFuzzer's entry point for one target, chosen at compile time (TIPCAST_FUZZ_ENTRY).
#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return tipcast_fuzz::TIPCAST_FUZZ_ENTRY(data, size);
}
