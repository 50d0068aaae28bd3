#pragma once
/// The fuzz input as a file, for the loaders that take paths: one fixed file per process (in a
/// per-process folder under /dev/shm, memory-backed), rewritten for every input so a run stays
/// fast. The folder is removed when the process exits normally.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace s2g::fuzz {

/// This process's scratch folder, made on first use.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path shm("/dev/shm");
    const auto base = std::filesystem::is_directory(shm, ec) ? shm : std::filesystem::temp_directory_path();
    auto d = base / ("s2g-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code e;
      std::filesystem::remove_all(ScratchDir(), e);
    });
    return d;
  }();
  return dir;
}

/// Writes the input to ScratchDir()/name (the name's extension picks the reader) and returns the path.
inline std::filesystem::path WriteInput(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const auto path = ScratchDir() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), size);
  return path;
}

/// The input as text (YAML loaders).
inline std::string Text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace s2g::fuzz
