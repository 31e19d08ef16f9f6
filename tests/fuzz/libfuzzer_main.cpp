// One libFuzzer executable per target (AVSA_FUZZ_TARGET names it).
#include <cstdlib>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const avsa::fuzz::Target t = avsa::fuzz::target(AVSA_FUZZ_TARGET);
  if (t == nullptr) std::abort();
  return t(data, size);
}
