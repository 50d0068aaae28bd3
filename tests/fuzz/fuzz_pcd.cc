// libFuzzer target: the PCD reader (core::ReadPcd) on any bytes. A failed Status is fine; a crash,
// sanitizer report, uncaught exception, hang or huge allocation is a finding.
#include "fuzz_input.h"
#include "s2g/core/io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)s2g::core::ReadPcd(s2g::fuzz::WriteInput(data, size, "input.pcd"));
  return 0;
}
