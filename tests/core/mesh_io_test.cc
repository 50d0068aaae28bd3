// Mesh file IO: PLY, OBJ and STL round trips of primitive meshes, and readers' failure messages.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "s2g/core/io.h"
#include "s2g/core/mesh.h"
#include "temp_dir.h"

namespace s2g::core {
namespace {
namespace fs = std::filesystem;
using s2g::testing::Slurp;
using s2g::testing::Spit;
using s2g::testing::TempDir;

TriangleMesh TestBox() {
  Box b;
  b.center = Eigen::Vector3d(0.1, -0.2, 0.75);
  b.size = Eigen::Vector3d(0.16, 0.065, 0.14);
  b.rotation = Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return MakeBoxMesh(b);
}

TriangleMesh TestCylinder() {
  Cylinder c;
  c.center = Eigen::Vector3d(-0.3, 0.4, 0.81);
  c.axis = Eigen::Vector3d(0.2, -0.1, 1.0).normalized();
  c.radius = 0.033;
  c.height = 0.12;
  return MakeCylinderMesh(c, 40);
}

// Float storage: relative 2^-24 of the coordinate magnitude (< 1.5 here).
constexpr double kFloatTol = 1.5 * 6e-8;

void ExpectSameIndexedMesh(const TriangleMesh& a, const TriangleMesh& b, double tol) {
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  ASSERT_EQ(a.num_faces(), b.num_faces());
  EXPECT_LE((a.vertices - b.vertices).cwiseAbs().maxCoeff(), tol);
  EXPECT_EQ(a.faces, b.faces);
}

class core_MeshIo : public ::testing::Test {
 protected:
  TempDir dir_{"mesh_io"};
};

TEST_F(core_MeshIo, PlyRoundTripKeepsVerticesAndFaces) {
  for (const TriangleMesh& m : {TestBox(), TestCylinder()}) {
    const fs::path path = dir_ / "m.ply";
    ASSERT_TRUE(WriteMesh(path, m).ok());
    EXPECT_EQ(Slurp(path).rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
    auto r = ReadMesh(path);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ExpectSameIndexedMesh(r.value(), m, kFloatTol);
    EXPECT_TRUE(r.value().IsWatertight());
  }
}

TEST_F(core_MeshIo, ObjRoundTripKeepsVerticesAndFaces) {
  for (const TriangleMesh& m : {TestBox(), TestCylinder()}) {
    const fs::path path = dir_ / "m.obj";
    ASSERT_TRUE(WriteMesh(path, m).ok());
    auto r = ReadMesh(path);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ExpectSameIndexedMesh(r.value(), m, 1e-8);  // 9 significant digits
    EXPECT_TRUE(r.value().IsWatertight());
  }
}

// STL stores a triangle soup, each facet its own three corners, in order: read back, the corners at
// one position are one vertex again, so a closed mesh is closed.
TEST_F(core_MeshIo, StlRoundTripKeepsEveryFacet) {
  for (const TriangleMesh& m : {TestBox(), TestCylinder()}) {
    const fs::path path = dir_ / "m.stl";
    ASSERT_TRUE(WriteMesh(path, m).ok());
    EXPECT_EQ(fs::file_size(path), 84u + 50u * m.num_faces());
    auto r = ReadMesh(path);
    ASSERT_TRUE(r.ok()) << r.status().message();
    const TriangleMesh& s = r.value();
    ASSERT_EQ(s.num_faces(), m.num_faces());
    ASSERT_EQ(s.num_vertices(), m.num_vertices());
    EXPECT_TRUE(m.IsWatertight());
    EXPECT_TRUE(s.IsWatertight());
    double max_err = 0.0;
    for (Eigen::Index f = 0; f < m.faces.cols(); ++f)
      for (int k = 0; k < 3; ++k)
        max_err = std::max(max_err, (s.vertices.col(s.faces(k, f)) - m.vertices.col(m.faces(k, f))).cwiseAbs().maxCoeff());
    EXPECT_LE(max_err, kFloatTol);
    EXPECT_NEAR(s.Volume(), m.Volume(), 1e-6 * m.Volume());
    EXPECT_NEAR(s.SurfaceArea(), m.SurfaceArea(), 1e-6 * m.SurfaceArea());
  }
}

TEST_F(core_MeshIo, ReadsAsciiStlAndAsciiPly) {
  const fs::path stl = dir_ / "tri.stl";
  Spit(stl,
       "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 2 0\n"
       "  endloop\n endfacet\nendsolid t\n");
  auto s = ReadMesh(stl);
  ASSERT_TRUE(s.ok()) << s.status().message();
  ASSERT_EQ(s.value().num_faces(), 1u);
  EXPECT_DOUBLE_EQ(s.value().SurfaceArea(), 1.0);
  EXPECT_EQ(s.value().vertices.col(2), Eigen::Vector3d(0, 2, 0));

  const fs::path ply = dir_ / "quad.ply";
  Spit(ply,
       "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n2 0 0\n2 3 0\n0 3 0\n4 0 1 2 3\n");
  auto p = ReadMesh(ply);
  ASSERT_TRUE(p.ok()) << p.status().message();
  ASSERT_EQ(p.value().num_faces(), 2u);  // the quad is fan-triangulated
  EXPECT_DOUBLE_EQ(p.value().SurfaceArea(), 6.0);
  EXPECT_EQ(p.value().faces.col(1), Eigen::Vector3i(0, 2, 3));
}

// A valid one-facet ASCII STL shorter than a binary STL header (84 bytes).
TEST_F(core_MeshIo, ReadsAsciiStlShorterThanABinaryHeader) {
  const fs::path stl = dir_ / "tiny.stl";
  Spit(stl, "solid t\nfacet\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n");
  ASSERT_LT(fs::file_size(stl), 84u);
  auto s = ReadMesh(stl);
  ASSERT_EQ(s.value().num_faces(), 1u);
  EXPECT_DOUBLE_EQ(s.value().SurfaceArea(), 0.5);
}

TEST_F(core_MeshIo, ObjQuadsNegativeIndicesAndSlashesAreRead) {
  const fs::path path = dir_ / "quad.obj";
  Spit(path, "# a quad\nv 0 0 0\nv 2 0 0\nv 2 3 0\nv 0 3 0\nvt 0 0\nf 1/1 2/1/1 -2 -1\n");
  auto r = ReadMesh(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r.value().num_faces(), 2u);
  EXPECT_EQ(r.value().faces.col(0), Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(r.value().faces.col(1), Eigen::Vector3i(0, 2, 3));
  EXPECT_DOUBLE_EQ(r.value().SurfaceArea(), 6.0);
}

TEST_F(core_MeshIo, MalformedObjFailsNamingFileAndLine) {
  const fs::path path = dir_ / "bad.obj";
  Spit(path, "# three vertices\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  auto r = ReadMesh(path);
  ASSERT_FALSE(r.ok());
  const std::string& msg = r.status().message();
  EXPECT_NE(msg.find(path.string() + ":6:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'9'"), std::string::npos) << msg;

  Spit(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 x 3\n");
  r = ReadMesh(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(path.string() + ":5:"), std::string::npos) << r.status().message();

  Spit(path, "v 0 0 0\nv 1 zero 0\n");
  r = ReadMesh(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(path.string() + ":2:"), std::string::npos) << r.status().message();
}

TEST_F(core_MeshIo, BadFilesFailNamingTheFile) {
  const fs::path missing = dir_ / "missing.ply";
  auto r = ReadMesh(missing);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(missing.string()), std::string::npos) << r.status().message();

  const fs::path ext = dir_ / "mesh.off";
  Spit(ext, "OFF\n");
  r = ReadMesh(ext);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(ext.string()), std::string::npos) << r.status().message();

  const fs::path notply = dir_ / "text.ply";
  Spit(notply, "hello\n");
  r = ReadMesh(notply);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(notply.string()), std::string::npos) << r.status().message();

  // A binary PLY cut short.
  const fs::path cut = dir_ / "cut.ply";
  ASSERT_TRUE(WriteMesh(cut, TestCylinder()).ok());
  fs::resize_file(cut, fs::file_size(cut) - 5);
  r = ReadMesh(cut);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(cut.string()), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("truncated"), std::string::npos) << r.status().message();

  // A binary STL cut short.
  const fs::path cut_stl = dir_ / "cut.stl";
  ASSERT_TRUE(WriteMesh(cut_stl, TestBox()).ok());
  fs::resize_file(cut_stl, fs::file_size(cut_stl) - 10);
  r = ReadMesh(cut_stl);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(cut_stl.string()), std::string::npos) << r.status().message();
}

// Found by fuzz_ply (tests/fuzz/corpus/fuzz_ply/regression_*): a header whose counts the data cannot
// hold made the reader loop 400 million times (timeout) or size a list from a negative count.
TEST_F(core_MeshIo, PlyCountsBeyondTheDataAreRefusedBeforeReading) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex ";
  const std::string props = "\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string faces = "element face 1\nproperty list char int vertex_indices\nend_header\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      // 400 million vertices declared (no properties: the fuzzer's line 'pro\xf4pye frloat x'), 3 bytes given.
      {head + "400000000\npro\xf4pye frloat x\nelement face 0\nend_header\n0 0 0\n",
       "PLY header declares 400000000 'vertex' elements, more than its 6 bytes of data hold"},
      {head + "400000000" + props + faces + "0 0 0\n",
       "PLY header declares 400000000 'vertex' elements, more than its 6 bytes of data hold"},
      {head + "3" + props + faces + "0 0 0\n1 0 0\n0 1 0\n-1 0 1 2\n", "has a list of length -1.000000"},
      {head + "3" + props + faces + "0 0 0\n1 0 0\n0 1 0\n3 0 1 1e30\n", "has list entry 1000000000000000019884624838656"},
  };
  for (const auto& [text, expected] : cases) {
    const fs::path path = dir_ / "lying.ply";
    Spit(path, text);
    const auto r = ReadMesh(path);
    ASSERT_FALSE(r.ok()) << expected;
    EXPECT_EQ(r.status().message().rfind(path.string() + ": ", 0), 0u) << r.status().message();
    EXPECT_NE(r.status().message().find(expected), std::string::npos) << r.status().message();
  }
}

// Found by fuzz_stl (tests/fuzz/corpus/fuzz_stl/regression_endfacet_without_vertices.stl): an ASCII
// facet whose `vertex` lines are broken ended with no vertex at all, and its indices were -3, -2, -1.
TEST_F(core_MeshIo, AsciiStlFacetsWithoutTheirThreeVerticesAreRefused) {
  const std::string facet = " facet normal 0 0 0\n  outer loop\n";
  const std::string v = "   vertex 0 0 0\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"solid t\n" + facet + "  endloop\n endfacet\nendsolid t\n", "ASCII STL facet 1 without 3 vertices"},
      {"solid t\n" + facet + v + v + "  endloop\n endfacet\nendsolid t\n", "ASCII STL facet 1 without 3 vertices"},
      {"solid t\n" + facet + v + v + v + "  endloop\n endfacet\n" + facet + v + v + v + v + "  endloop\n endfacet\nendsolid t\n",
       "ASCII STL facet 2 without 3 vertices"},
  };
  for (const auto& [text, expected] : cases) {
    const fs::path path = dir_ / "broken.stl";
    Spit(path, text);
    const auto r = ReadMesh(path);
    ASSERT_FALSE(r.ok()) << expected;
    EXPECT_EQ(r.status().message(), path.string() + ": " + expected);
  }
}

TEST_F(core_MeshIo, WriteMeshRejectsUnknownExtensionAndLeavesNoFile) {
  const fs::path path = dir_ / "mesh.xyz";
  const Status s = WriteMesh(path, TestBox());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(path.string()), std::string::npos) << s.message();
  EXPECT_TRUE(fs::is_empty(dir_.path()));
}

TEST_F(core_MeshIo, WriteAtomicallyLeavesTargetUntouchedOnFailure) {
  const fs::path path = dir_ / "keep.txt";
  ASSERT_TRUE(WriteTextFile(path, "original").ok());
  Status s = WriteAtomically(path, [](const fs::path& tmp) {
    Spit(tmp, "partial");
    return Status::Fail("simulated failure");
  });
  EXPECT_FALSE(s.ok());
  s = WriteAtomically(path, [](const fs::path& tmp) -> Status {
    Spit(tmp, "partial");
    throw std::runtime_error("boom");
  });
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("boom"), std::string::npos) << s.message();
  auto text = ReadTextFile(path);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(text.value(), "original");
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_.path())) ++files;
  EXPECT_EQ(files, 1);  // no temporary left behind
}

}  // namespace
}  // namespace s2g::core
