// libFuzzer target: the scene-file parser (scenes::ParseSceneSpec) and, for small inputs, the
// compiler of what it accepts (scenes::CompileScene: meshes, stacking, the interpenetration check).
#include "fuzz_input.h"
#include "s2g/scenes/scene.h"

namespace {
// Inputs up to this size are compiled as well as parsed: a few objects, so one input compiles in
// milliseconds; larger ones (many objects, each pair checked for interpenetration) only parse.
constexpr std::size_t kMaxCompiledInputBytes = 2048;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto spec = s2g::scenes::ParseSceneSpec(s2g::fuzz::Text(data, size), "scene.yaml", s2g::fuzz::ScratchDir());
  if (spec.ok() && size <= kMaxCompiledInputBytes) (void)s2g::scenes::CompileScene(spec.value());
  return 0;
}
