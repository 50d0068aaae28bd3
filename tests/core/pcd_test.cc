// PCD reading and writing (DESIGN.md "Scan" contract): our reader and writer against each other and
// against PCL's own reader and writer, for every encoding, with organized clouds, NaNs and labels.
#include <gtest/gtest.h>

#include <fstream>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "s2g/core/io.h"
#include "temp_dir.h"

namespace s2g::core {
namespace {
namespace fs = std::filesystem;
using s2g::testing::Slurp;
using s2g::testing::Spit;
using s2g::testing::TempDir;

constexpr int kWidth = 8, kHeight = 6;

// A non-identity sensor pose: a rotation about a skew axis and an offset.
Pose SensorPose() {
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.25, -0.9, 1.35);
  return X;
}

bool IsNanCell(int i) { return i % 5 == 0 || i == 13; }

// An organized 8 x 6 cloud: row-major, NaN in some cells (label 0 there), labels up to 2^32 - 1.
PointCloud OrganizedCloud() {
  PointCloud c;
  c.width = kWidth;
  c.height = kHeight;
  c.xyz.resize(3, kWidth * kHeight);
  c.label.resize(kWidth * kHeight);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < kWidth * kHeight; ++i) {
    const int u = i % kWidth, v = i / kWidth;
    if (IsNanCell(i)) {
      c.xyz.col(i).setConstant(nan);
      c.label[static_cast<std::size_t>(i)] = kLabelNone;
    } else {
      // Values that are not short decimals, so that ASCII precision matters.
      c.xyz.col(i) << 0.0123456789f * static_cast<float>(u) - 0.05f, -0.3333333f + 0.017f * static_cast<float>(v),
          1.23456789f + 0.001f * static_cast<float>(i);
      c.label[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(i % 4);
    }
  }
  c.label[7] = 4294967295u;  // the full range of "U 4"
  c.label[8] = 123456789u;
  c.X_WS = SensorPose();
  return c;
}

struct Encoding {
  PcdEncoding encoding;
  const char* name;
  const char* data_line;
};
const Encoding kEncodings[] = {{PcdEncoding::kAscii, "ascii", "DATA ascii"},
                               {PcdEncoding::kBinary, "binary", "DATA binary"},
                               {PcdEncoding::kBinaryCompressed, "binary_compressed", "DATA binary_compressed"}};

// The header lines of a PCD file, keyed by their first word.
std::map<std::string, std::string> Header(const fs::path& path) {
  std::istringstream in(Slurp(path));
  std::map<std::string, std::string> h;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto sp = line.find(' ');
    const std::string key = line.substr(0, sp);
    h[key] = line;
    if (key == "DATA") break;
  }
  return h;
}

void ExpectRotationNear(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, double tol) {
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), tol) << "got\n" << a << "\nexpected\n" << b;
}

TEST(core_Pcd, OrganizedRoundTripEveryEncodingWithOurReaderAndPcls) {
  const PointCloud cloud = OrganizedCloud();
  TempDir dir("pcd_rt");
  for (const auto& enc : kEncodings) {
    SCOPED_TRACE(enc.name);
    const fs::path path = dir / (std::string("scan_") + enc.name + ".pcd");
    const Status w = WritePcd(path, cloud, enc.encoding);
    ASSERT_TRUE(w.ok()) << w.message();

    // The header follows the scan contract.
    const auto h = Header(path);
    EXPECT_EQ(h.at("VERSION"), "VERSION 0.7");
    EXPECT_EQ(h.at("FIELDS"), "FIELDS x y z label");
    EXPECT_EQ(h.at("SIZE"), "SIZE 4 4 4 4");
    EXPECT_EQ(h.at("TYPE"), "TYPE F F F U");
    EXPECT_EQ(h.at("WIDTH"), "WIDTH 8");
    EXPECT_EQ(h.at("HEIGHT"), "HEIGHT 6");
    EXPECT_EQ(h.at("POINTS"), "POINTS 48");
    EXPECT_EQ(h.at("DATA"), enc.data_line);
    ASSERT_TRUE(h.count("VIEWPOINT"));

    // (a) our reader.
    auto r = ReadPcd(path);
    ASSERT_TRUE(r.ok()) << r.status().message();
    const PointCloud& back = r.value();
    EXPECT_EQ(back.width, kWidth);
    EXPECT_EQ(back.height, kHeight);
    ASSERT_EQ(back.size(), cloud.size());
    ASSERT_TRUE(back.has_labels());
    EXPECT_TRUE(back.view.empty());
    EXPECT_FALSE(back.has_normals());
    for (Eigen::Index i = 0; i < back.xyz.cols(); ++i) {
      const auto iu = static_cast<std::size_t>(i);
      EXPECT_EQ(back.label[iu], cloud.label[iu]) << "point " << i;
      for (int k = 0; k < 3; ++k) {
        if (IsNanCell(static_cast<int>(i))) {
          EXPECT_TRUE(std::isnan(back.xyz(k, i))) << "point " << i;
        } else {
          // Binary is bit-exact; ASCII is written with 8 significant digits.
          EXPECT_NEAR(back.xyz(k, i), cloud.xyz(k, i), enc.encoding == PcdEncoding::kAscii ? 2e-7 : 0.0)
              << "point " << i << " coordinate " << k;
        }
      }
      EXPECT_EQ(back.valid(iu), !IsNanCell(static_cast<int>(i)));
    }
    EXPECT_LT((back.X_WS.translation() - cloud.X_WS.translation()).cwiseAbs().maxCoeff(), 1e-6);
    ExpectRotationNear(back.X_WS.linear(), cloud.X_WS.linear(), 1e-6);

    // (b) PCL's own reader, into its own point type.
    pcl::PointCloud<pcl::PointXYZL> pc;
    ASSERT_EQ(pcl::io::loadPCDFile(path.string(), pc), 0);
    EXPECT_EQ(pc.width, 8u);
    EXPECT_EQ(pc.height, 6u);
    EXPECT_TRUE(pc.isOrganized());
    EXPECT_FALSE(pc.is_dense);
    ASSERT_EQ(pc.size(), cloud.size());
    for (int v = 0; v < kHeight; ++v)
      for (int u = 0; u < kWidth; ++u) {
        const int i = v * kWidth + u;
        const pcl::PointXYZL& p = pc.at(u, v);  // (column, row)
        EXPECT_EQ(p.label, cloud.label[static_cast<std::size_t>(i)]) << "point " << i;
        const float xyz[3] = {p.x, p.y, p.z};
        for (int k = 0; k < 3; ++k) {
          if (IsNanCell(i)) {
            EXPECT_TRUE(std::isnan(xyz[k])) << "point " << i;
          } else {
            EXPECT_NEAR(xyz[k], cloud.xyz(k, i), enc.encoding == PcdEncoding::kAscii ? 2e-7 : 0.0) << "point " << i;
          }
        }
      }
    const Eigen::Vector3d origin = pc.sensor_origin_.head<3>().cast<double>();
    EXPECT_LT((origin - cloud.X_WS.translation()).cwiseAbs().maxCoeff(), 1e-6) << origin.transpose();
    ExpectRotationNear(pc.sensor_orientation_.cast<double>().normalized().toRotationMatrix(), cloud.X_WS.linear(),
                       1e-6);
  }
}

TEST(core_Pcd, BinaryCompressedIsTheDefaultEncoding) {
  TempDir dir("pcd_default");
  const fs::path path = dir / "default.pcd";
  ASSERT_TRUE(WritePcd(path, OrganizedCloud()).ok());
  EXPECT_EQ(Header(path).at("DATA"), "DATA binary_compressed");
}

// The other direction: a file written by PCL (its own point type and writer) reads into our cloud.
TEST(core_Pcd, ReadsFilesWrittenByPcl) {
  pcl::PointCloud<pcl::PointXYZL> pc(4, 3);
  for (std::size_t i = 0; i < pc.size(); ++i) {
    auto& p = pc[i];
    p.x = 0.1f * static_cast<float>(i);
    p.y = -0.2f * static_cast<float>(i);
    p.z = 1.0f + 0.3f * static_cast<float>(i);
    p.label = static_cast<std::uint32_t>(10 * i + 1);
  }
  pc[5].x = pc[5].y = pc[5].z = std::numeric_limits<float>::quiet_NaN();
  pc.is_dense = false;
  const Pose X = SensorPose();
  pc.sensor_origin_ << X.translation().cast<float>(), 0.0f;
  pc.sensor_orientation_ = Eigen::Quaternionf(X.linear().cast<float>());
  TempDir dir("pcd_from_pcl");
  for (int binary = 0; binary < 2; ++binary) {
    SCOPED_TRACE(binary ? "binary_compressed" : "ascii");
    const fs::path path = dir / (binary ? "pcl_bc.pcd" : "pcl_ascii.pcd");
    pcl::PCDWriter writer;
    ASSERT_EQ(binary ? writer.writeBinaryCompressed(path.string(), pc) : writer.writeASCII(path.string(), pc), 0);
    auto r = ReadPcd(path);
    ASSERT_TRUE(r.ok()) << r.status().message();
    const PointCloud& c = r.value();
    EXPECT_EQ(c.width, 4);
    EXPECT_EQ(c.height, 3);
    ASSERT_EQ(c.size(), 12u);
    ASSERT_TRUE(c.has_labels());
    for (std::size_t i = 0; i < 12; ++i) {
      EXPECT_EQ(c.label[i], 10 * i + 1);
      EXPECT_EQ(c.valid(i), i != 5);
      if (i != 5) {
        EXPECT_NEAR(c.xyz(2, static_cast<Eigen::Index>(i)), pc[i].z, 1e-6);
      }
    }
    EXPECT_LT((c.X_WS.translation() - X.translation()).norm(), 1e-6);
    ExpectRotationNear(c.X_WS.linear(), X.linear(), 1e-6);
  }
}

TEST(core_Pcd, UnorganizedRoundTripWithViewAndNormals) {
  PointCloud c = PointCloud::Unorganized(5);
  c.view = {0, 1, 1, 2, 7};
  c.label = {1, 2, 3, 4, 5};
  c.normals.resize(3, 5);
  for (int i = 0; i < 5; ++i) {
    c.xyz.col(i) << static_cast<float>(i), 2.0f * static_cast<float>(i), -0.5f;
    c.normals.col(i) = Eigen::Vector3f(1.0f, static_cast<float>(i), 2.0f).normalized();
  }
  TempDir dir("pcd_unorg");
  const fs::path path = dir / "views.pcd";
  ASSERT_TRUE(WritePcd(path, c, PcdEncoding::kBinary).ok());
  EXPECT_EQ(Header(path).at("FIELDS"), "FIELDS x y z label view normal_x normal_y normal_z");
  auto r = ReadPcd(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const PointCloud& b = r.value();
  EXPECT_EQ(b.width, 5);
  EXPECT_EQ(b.height, 1);
  EXPECT_FALSE(b.organized());
  EXPECT_EQ(b.view, c.view);
  EXPECT_EQ(b.label, c.label);
  ASSERT_TRUE(b.has_normals());
  EXPECT_EQ((b.normals - c.normals).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_EQ((b.xyz - c.xyz).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_TRUE(b.X_WS.isApprox(Pose::Identity()));
}

// The end of the data section: PCL's binary writer pads the file with zeros to a whole page, so
// cutting the file's last bytes would only remove padding. Binary data ends after POINTS x 16 bytes;
// compressed data after its 8-byte size header and the compressed bytes.
std::uintmax_t DataEnd(const fs::path& path, PcdEncoding encoding) {
  const std::string text = Slurp(path);
  const std::string data_line = encoding == PcdEncoding::kBinary ? "DATA binary\n" : "DATA binary_compressed\n";
  const auto start = text.find(data_line) + data_line.size();
  if (encoding == PcdEncoding::kBinary) return start + kWidth * kHeight * 16u;
  std::uint32_t compressed = 0;
  std::memcpy(&compressed, text.data() + start, 4);
  return start + 8u + compressed;
}

TEST(core_Pcd, TruncatedBinaryAndCompressedFilesFailNamingTheFile) {
  TempDir dir("pcd_trunc");
  for (const auto& enc : {kEncodings[1], kEncodings[2]}) {
    SCOPED_TRACE(enc.name);
    const fs::path path = dir / (std::string("cut_") + enc.name + ".pcd");
    ASSERT_TRUE(WritePcd(path, OrganizedCloud(), enc.encoding).ok());
    const std::uintmax_t end = DataEnd(path, enc.encoding);
    ASSERT_LE(end, fs::file_size(path));
    // Without the padding the file is complete and reads back.
    fs::resize_file(path, end);
    auto full = ReadPcd(path);
    ASSERT_TRUE(full.ok()) << full.status().message();
    EXPECT_EQ(full.value().label, OrganizedCloud().label);
    for (std::uintmax_t cut : {std::uintmax_t{1}, std::uintmax_t{7}, std::uintmax_t{100}}) {
      SCOPED_TRACE("cut " + std::to_string(cut));
      ASSERT_TRUE(WritePcd(path, OrganizedCloud(), enc.encoding).ok());
      fs::resize_file(path, end - cut);
      auto r = ReadPcd(path);
      ASSERT_FALSE(r.ok());
      const std::string& msg = r.status().message();
      EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    }
    // Cut inside the compressed size header, or right after the DATA line.
    ASSERT_TRUE(WritePcd(path, OrganizedCloud(), enc.encoding).ok());
    const std::string text = Slurp(path);
    fs::resize_file(path, text.find("\nDATA ") + std::strlen(enc.data_line) + 2 + 3);
    auto r = ReadPcd(path);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find(path.string()), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find("truncated"), std::string::npos) << r.status().message();
  }
}

// Corrupt binary_compressed data (issue 10) is found before PCL reads it, so PCL prints nothing and
// the message says what is wrong: a size header that disagrees with POINTS, or an LZF stream whose
// first control byte is made a back reference to before the data's start.
TEST(core_Pcd, CorruptCompressedDataIsNamedWithoutPclsConsoleLines) {
  TempDir dir("pcd_corrupt");
  const fs::path path = dir / "corrupt.pcd";
  const auto corrupt = [&](std::size_t at, const std::string& bytes) {
    EXPECT_TRUE(WritePcd(path, OrganizedCloud(), PcdEncoding::kBinaryCompressed).ok());
    std::string text = Slurp(path);
    const std::size_t start = text.find("DATA binary_compressed\n") + std::strlen("DATA binary_compressed\n");
    text.replace(start + at, bytes.size(), bytes);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
    ::testing::internal::CaptureStderr();
    auto r = ReadPcd(path);
    const std::string printed = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(printed, "");
    return r.ok() ? std::string("read") : r.status().message();
  };
  const std::size_t bytes = kWidth * kHeight * 16u;
  const std::string unpacked = {static_cast<char>((bytes + 16) & 0xff), static_cast<char>((bytes + 16) >> 8 & 0xff),
                                static_cast<char>((bytes + 16) >> 16 & 0xff), 0};
  EXPECT_NE(corrupt(4, unpacked).find("corrupt.pcd: corrupt PCD: binary_compressed data unpacks to " + std::to_string(bytes + 16) +
                                      " bytes, but the header's " + std::to_string(kWidth * kHeight) + " points of 16 bytes need " +
                                      std::to_string(bytes)),
            std::string::npos)
      << corrupt(4, unpacked);
  EXPECT_NE(corrupt(8, "\xe0\xff").find("corrupt PCD: binary_compressed data: a back reference at byte 0 points before the data's start"),
            std::string::npos)
      << corrupt(8, "\xe0\xff");
}

// VIEWPOINT is stored in the header as text. A sensor pose with many significant digits (as any
// computed pose has) should survive to well below a micrometre.
// Found by fuzz_pcd (tests/fuzz/corpus/fuzz_pcd/regression_*): PCL 1.13 crashed on a SIZE line
// before FIELDS (here FIELDS is misspelt), read freed memory when the data began with a header
// keyword, and allocates for a POINTS count the data does not hold.
// Each bad header is refused by name before PCL reads it.
TEST(core_Pcd, BadHeadersAreRefusedBeforePclReadsThem) {
  TempDir dir("pcd_header");
  const fs::path path = dir / "bad.pcd";
  const std::string tail = "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n";
  const std::string good = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"VERSION 0.7\nF'IELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nHEIGHT 1\n" + tail,
       "not a PCD file (header line 'F'IELDS' is none of VERSION FIELDS"},
      {"VERSION 0.7\nSIZE 4 4 4\nFIELDS x y z\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n" + tail, "corrupt PCD header: SIZE before FIELDS"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n" + tail, "corrupt PCD header: 2 SIZE entries for 3 FIELDS"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n" + tail,
       "corrupt PCD header: field 'z' has SIZE 3, TYPE F, COUNT 1"},
      {good + "WIDTH 2\n" + tail, "corrupt PCD header: WIDTH given twice"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\n" + tail,
       "corrupt PCD header: WIDTH 3 x HEIGHT 1 is not POINTS 1"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -1\nHEIGHT 1\n" + tail,
       "corrupt PCD header: WIDTH is not a count up to 4294967295"},
      {good + "VIEWPOINT 0 0 0 1 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n", "VIEWPOINT must be a position within 1000 m of the origin and a unit quaternion (w x y z), got '0 0 0 1 0 0'"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100000000\nHEIGHT 40\nPOINTS 4000000000\nDATA ascii\n1 2 3\n",
       "truncated PCD: header says 4000000000 points of 3 values but the ascii data holds 6 bytes"},
      // PCL reads on past DATA: binary data starting 'COLUMNS' redefined the fields (use after free).
      {good + "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA binary\nCOLUMNS a b\n",
       "corrupt PCD: the data after the header begins with 'COLUMNS', a header keyword"},
  };
  for (const auto& [text, expected] : cases) {
    Spit(path, text);
    const auto r = ReadPcd(path);
    ASSERT_FALSE(r.ok()) << expected;
    EXPECT_EQ(r.status().message().rfind(path.string() + ": ", 0), 0u) << r.status().message();
    EXPECT_NE(r.status().message().find(expected), std::string::npos) << r.status().message();
  }
  Spit(path, good + tail);
  const auto r = ReadPcd(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r.value().xyz.col(0), Eigen::Vector3f(1, 2, 3));
}

TEST(core_Pcd, ViewpointKeepsItsPrecision) {
  PointCloud c = OrganizedCloud();
  c.X_WS.translation() = Eigen::Vector3d(1.23456789, -0.987654321, 2.71828183);
  TempDir dir("pcd_vp");
  const fs::path path = dir / "vp.pcd";
  ASSERT_TRUE(WritePcd(path, c, PcdEncoding::kBinary).ok());
  auto r = ReadPcd(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const double err = (r.value().X_WS.translation() - c.X_WS.translation()).cwiseAbs().maxCoeff();
  // Float storage alone allows ~1.2e-7 at these magnitudes (2^-24 relative).
  EXPECT_LT(err, 1e-6);
}

TEST(core_Pcd, MissingFileFailsNamingTheFile) {
  TempDir dir("pcd_missing");
  const fs::path path = dir / "no_such_scan.pcd";
  auto r = ReadPcd(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(path.string()), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("no such file"), std::string::npos) << r.status().message();
}

TEST(core_Pcd, TextFileThatIsNotAPcdFailsNamingTheFile) {
  TempDir dir("pcd_text");
  const fs::path path = dir / "notes.pcd";
  Spit(path, "these are my notes\nnot a point cloud\n1 2 3\n");
  auto r = ReadPcd(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(path.string()), std::string::npos) << r.status().message();
}

TEST(core_Pcd, FileWithoutXyzFailsNamingTheField) {
  TempDir dir("pcd_noxyz");
  const fs::path path = dir / "intensity.pcd";
  Spit(path,
       "VERSION 0.7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
       "POINTS 2\nDATA ascii\n1.0\n2.0\n");
  auto r = ReadPcd(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(path.string()), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("'x'"), std::string::npos) << r.status().message();
}

TEST(core_Pcd, WriteIntoMissingFolderFailsAndLeavesNothing) {
  TempDir dir("pcd_nofolder");
  const fs::path path = dir / "missing" / "scan.pcd";
  const Status s = WritePcd(path, OrganizedCloud());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(path.string()), std::string::npos) << s.message();
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace s2g::core
