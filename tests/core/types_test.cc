// Value types: consistency checks throw on misuse, Select carries every per-point array, Result and
// Status behave as documented.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "s2g/core/io.h"
#include "s2g/core/status.h"
#include "s2g/core/types.h"

namespace s2g::core {
namespace {

PointCloud Cloud(int n) {
  PointCloud c = PointCloud::Unorganized(static_cast<std::size_t>(n));
  c.label.resize(static_cast<std::size_t>(n));
  c.view.resize(static_cast<std::size_t>(n));
  c.normals.resize(3, n);
  for (int i = 0; i < n; ++i) {
    c.xyz.col(i) << static_cast<float>(i), static_cast<float>(10 * i), static_cast<float>(-i);
    c.label[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(100 + i);
    c.view[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(i % 3);
    c.normals.col(i) = Eigen::Vector3f(0, 0, 1);
  }
  c.X_WS.translation() = Eigen::Vector3d(1, 2, 3);
  return c;
}

std::string ThrownMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no throw>";
}

TEST(core_PointCloud, CheckConsistentThrowsOnMismatchedSizes) {
  EXPECT_NO_THROW(Cloud(6).CheckConsistent());
  EXPECT_NO_THROW(PointCloud().CheckConsistent());
  PointCloud plain = PointCloud::Unorganized(4);  // no labels, views or normals is fine
  EXPECT_NO_THROW(plain.CheckConsistent());

  PointCloud c = Cloud(6);
  c.label.pop_back();
  EXPECT_NE(ThrownMessage([&] { c.CheckConsistent(); }).find("5 labels for 6 points"), std::string::npos);
  c = Cloud(6);
  c.view.push_back(0);
  EXPECT_NE(ThrownMessage([&] { c.CheckConsistent(); }).find("7 view indices for 6 points"), std::string::npos);
  c = Cloud(6);
  c.normals.resize(3, 2);
  EXPECT_NE(ThrownMessage([&] { c.CheckConsistent(); }).find("2 normals for 6 points"), std::string::npos);
  c = Cloud(6);
  c.width = 4;
  c.height = 2;
  EXPECT_NE(ThrownMessage([&] { c.CheckConsistent(); }).find("width 4 x height 2 != 6 points"), std::string::npos);
  c.width = 3;
  EXPECT_NO_THROW(c.CheckConsistent());
  EXPECT_TRUE(c.organized());
  // Writers check before writing.
  c.width = 5;
  EXPECT_THROW(WritePcd("unused.pcd", c), Error);
}

TEST(core_PointCloud, SelectCarriesEveryArrayAndThrowsOnBadIndices) {
  PointCloud c = Cloud(6);
  c.width = 3;
  c.height = 2;
  c.xyz(0, 4) = std::numeric_limits<float>::quiet_NaN();
  const PointCloud s = c.Select({5, 0, 4, 5});
  EXPECT_NO_THROW(s.CheckConsistent());
  EXPECT_EQ(s.size(), 4u);
  EXPECT_EQ(s.width, 4);
  EXPECT_EQ(s.height, 1);
  EXPECT_EQ(s.label, (std::vector<std::uint32_t>{105, 100, 104, 105}));
  EXPECT_EQ(s.view, (std::vector<std::uint32_t>{2, 0, 1, 2}));
  ASSERT_TRUE(s.has_normals());
  EXPECT_EQ(s.xyz.col(0), Eigen::Vector3f(5, 50, -5));
  EXPECT_EQ(s.xyz.col(1), Eigen::Vector3f(0, 0, 0));
  EXPECT_FALSE(s.valid(2));
  EXPECT_TRUE(s.X_WS.isApprox(c.X_WS));
  EXPECT_EQ(c.Select({}).size(), 0u);

  EXPECT_NE(ThrownMessage([&] { (void)c.Select({0, 6}); }).find("index 6 out of range"), std::string::npos);
  EXPECT_NE(ThrownMessage([&] { (void)c.Select({-1}); }).find("index -1 out of range"), std::string::npos);
}

// Misuse of the public API throws (DESIGN.md "Three kinds of error"): selecting from a cloud whose
// arrays disagree in size must not silently drop its labels or normals.
TEST(core_PointCloud, SelectOnAnInconsistentCloudThrows) {
  PointCloud c = Cloud(6);
  c.label.pop_back();  // 5 labels for 6 points
  bool threw = false;
  try {
    const PointCloud s = c.Select({0, 1});
  } catch (const Error&) {
    threw = true;
  }
  EXPECT_TRUE(threw);
  c = Cloud(6);
  c.normals.resize(3, 3);
  EXPECT_THROW((void)c.Select({0, 1}), Error);
  c = Cloud(6);
  c.width = 7;
  EXPECT_THROW((void)c.Select({0, 1}), Error);
}

TEST(core_Status, ResultAndStatusBehaveAsDocumented) {
  EXPECT_TRUE(Status::Ok().ok());
  EXPECT_EQ(Status::Ok().message(), "ok");
  const Status f = Status::Fail("x.pcd: broken");
  EXPECT_FALSE(f.ok());
  EXPECT_FALSE(static_cast<bool>(f));
  EXPECT_EQ(f.message(), "x.pcd: broken");
  EXPECT_THROW((void)Result<int>(Status::Ok()), Error);
  Result<int> bad(f);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(ThrownMessage([&] { (void)bad.value(); }).find("x.pcd: broken"), std::string::npos);
  Result<int> good(3);
  EXPECT_TRUE(good.ok());
  EXPECT_EQ(good.value(), 3);
  EXPECT_TRUE(good.status().ok());
}

TEST(core_Types, AnyOrthogonalIsUnitAndOrthogonal) {
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(0.3, -2, 0.1),
                                   Eigen::Vector3d(-1, 1e-9, 0)}) {
    const Eigen::Vector3d o = AnyOrthogonal(v);
    EXPECT_NEAR(o.norm(), 1.0, 1e-12);
    EXPECT_NEAR(o.dot(v), 0.0, 1e-12 * v.norm());
  }
  Plane p{Eigen::Vector3d::UnitZ(), -0.75};
  EXPECT_DOUBLE_EQ(p.SignedDistance(Eigen::Vector3d(3, 4, 1.0)), 0.25);
}

}  // namespace
}  // namespace s2g::core
