// libFuzzer target: the seed-file parser (modeling::ParseSeedFile).
#include "fuzz_input.h"
#include "s2g/modeling/supervised.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)s2g::modeling::ParseSeedFile(s2g::fuzz::Text(data, size), "seeds.yaml");
  return 0;
}
