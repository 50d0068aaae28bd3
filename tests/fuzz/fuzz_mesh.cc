// libFuzzer target: a mesh reader (core::ReadMesh, by extension) on any bytes; built once per format
// with S2G_FUZZ_MESH_EXT ".ply", ".obj" or ".stl" (tests/fuzz/CMakeLists.txt).
#include "fuzz_input.h"
#include "s2g/core/io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)s2g::core::ReadMesh(s2g::fuzz::WriteInput(data, size, std::string("input") + S2G_FUZZ_MESH_EXT));
  return 0;
}
