// libFuzzer target: the gripper-file parser (grasp::ParseGripper).
#include "fuzz_input.h"
#include "s2g/grasp/gripper.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)s2g::grasp::ParseGripper(s2g::fuzz::Text(data, size), "gripper.yaml");
  return 0;
}
