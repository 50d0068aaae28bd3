#include "s2g/reports/image.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "s2g/core/rng.h"

#include "temp_dir.h"

namespace fs = std::filesystem;
using s2g::reports::Image;

namespace {

using s2g::testing::TempDir;

}  // namespace

TEST(reports_png, RoundTripKeepsEveryPixelAndSize) {
  // Non-square, odd size; seeded random content including partial alpha.
  Image image = Image::Filled(37, 23, {0, 0, 0, 0});
  s2g::core::Rng rng(7);
  for (auto& b : image.rgba) b = static_cast<std::uint8_t>(rng.UniformInt(256));
  const TempDir tmp("png_round_trip");
  const fs::path path = tmp / "random.png";
  ASSERT_TRUE(s2g::reports::WritePng(path, image).ok());
  auto read = s2g::reports::ReadPng(path);
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read.value().width, 37);
  EXPECT_EQ(read.value().height, 23);
  ASSERT_EQ(read.value().rgba.size(), 37u * 23u * 4u);
  EXPECT_EQ(read.value().rgba, image.rgba);
  // Orientation: a pixel set at (x=5, y=2) comes back there, not flipped.
  image.SetPixel(5, 2, {1, 2, 3, 255});
  ASSERT_TRUE(s2g::reports::WritePng(path, image).ok());
  const auto pixel = s2g::reports::ReadPng(path).value().Pixel(5, 2);
  EXPECT_EQ(pixel[0], 1);
  EXPECT_EQ(pixel[1], 2);
  EXPECT_EQ(pixel[2], 3);
  EXPECT_EQ(pixel[3], 255);
  // No temporary file left beside the target.
  int files = 0;
  for (const auto& e : fs::directory_iterator(path.parent_path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(reports_png, ReadFailuresNameTheFile) {
  const TempDir tmp("png_fail");
  const fs::path dir = tmp.path();
  auto missing = s2g::reports::ReadPng(dir / "missing.png");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("missing.png"), std::string::npos);
  std::ofstream(dir / "garbage.png") << "this is not a png";
  auto garbage = s2g::reports::ReadPng(dir / "garbage.png");
  ASSERT_FALSE(garbage.ok());
  EXPECT_NE(garbage.status().message().find("garbage.png"), std::string::npos);
}

TEST(reports_png, WriteMisuseThrowsAndMissingFolderFails) {
  Image bad;
  bad.width = 4;
  bad.height = 4;
  bad.rgba.resize(10);
  EXPECT_THROW(s2g::reports::WritePng("x.png", bad), s2g::core::Error);
  EXPECT_THROW(s2g::reports::WritePng("x.png", Image::Filled(0, 3, {0, 0, 0, 0})),
               s2g::core::Error);
  const TempDir tmp("png_nodir");
  const auto s = s2g::reports::WritePng(tmp.path() / "no" / "such" / "a.png",
                                        Image::Filled(2, 2, {9, 9, 9, 255}));
  EXPECT_FALSE(s.ok());
  EXPECT_THROW(Image::Filled(2, 2, {0, 0, 0, 0}).Pixel(2, 0), s2g::core::Error);
}
