// libFuzzer target: an experiment file (eval::LoadExperiment: its scenes, grippers and sensors are
// loaded and checked too).
#include "fuzz_input.h"
#include "s2g/eval/experiment.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)s2g::eval::LoadExperiment(s2g::fuzz::WriteInput(data, size, "experiment.yaml"));
  return 0;
}
