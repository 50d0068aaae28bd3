#pragma once
/// 8-bit RGBA images and PNG files (libpng, kept out of this header).
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "s2g/core/status.h"

namespace s2g::reports {

/// An 8-bit RGBA image, rows top to bottom, pixels left to right, 4 bytes per pixel (straight,
/// not premultiplied, alpha).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  ///< width * height * 4 bytes

  /// An image of the given size with every pixel set to `rgba`. Throws core::Error for negative
  /// sizes.
  static Image Filled(int width, int height, std::array<std::uint8_t, 4> rgba);
  /// The pixel in column x, row y (row 0 is the top). Throws core::Error when out of range.
  std::array<std::uint8_t, 4> Pixel(int x, int y) const;
  /// Sets the pixel in column x, row y. Throws core::Error when out of range.
  void SetPixel(int x, int y, std::array<std::uint8_t, 4> rgba);
  /// Throws core::Error when rgba.size() != width * height * 4 or a size is negative.
  void CheckConsistent() const;
};

/// Writes an RGBA PNG atomically (temporary file beside `path`, then rename). Throws core::Error
/// for an inconsistent or empty image; returns a failure naming the file when it cannot be written.
core::Status WritePng(const std::filesystem::path& path, const Image& image);
/// Reads any PNG libpng understands (grey, palette, 16-bit, ...) converted to 8-bit RGBA.
core::Result<Image> ReadPng(const std::filesystem::path& path);

}  // namespace s2g::reports
