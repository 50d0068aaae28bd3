// libFuzzer target: a sensor file (sim::LoadSensor: a preset's name, kind and parameters, validated).
#include "fuzz_input.h"
#include "s2g/sim/sensor.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)s2g::sim::LoadSensor(s2g::fuzz::WriteInput(data, size, "sensor.yaml"));
  return 0;
}
