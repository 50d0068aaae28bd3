#include "s2g/scenes/generate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "s2g/core/rng.h"
#include "s2g/scenes/settle.h"
#include "tabletop.h"

namespace s2g::scenes {
using core::Result;
using core::Status;

namespace internal {
namespace {

// The Kinect looks at a point 5 cm above the table's centre (as the built-in scenes do, at z = 0.80)
// from 1 m away (the middle of the 0.8-1.2 m band), from the front (-y), down at 25-40 degrees (the
// built-in scenes: 31 degrees, 0.55 m down over 0.9 m; a robot's head camera over a table) and up to
// 20 degrees to either side.
constexpr double kLookAtAboveTableM = 0.05;
constexpr double kViewDistanceM = 1.0;
constexpr double kMinPitchDeg = 25, kMaxPitchDeg = 40, kMaxAzimuthDeg = 20;
// Its image (sim/sensors/kinect_v1.yaml: 640 x 480 px, f = 580 px). Objects stay 20 px inside the
// border, beyond the 15 px matching window of its disparity noise.
constexpr double kFocalPx = 580, kHalfWidthPx = 320, kHalfHeightPx = 240, kImageMarginPx = 20;

// Household sizes (metres), from the YCB object set (Calli et al. 2015) where it has the object.
// Boxes: gelatin box 0.028 x 0.085 x 0.073 .. cracker box 0.060 x 0.158 x 0.210.
constexpr double kBoxLengthM[] = {0.07, 0.20}, kBoxWidthM[] = {0.035, 0.10}, kBoxHeightM[] = {0.07, 0.22};
// Cans: tomato soup can r 0.033 h 0.101 .. master chef can r 0.051 h 0.139; a soda can h 0.122 and
// a tall jar up to 0.20.
constexpr double kCanRadiusM[] = {0.033, 0.051}, kCanHeightM[] = {0.09, 0.20};
// Bowls: the YCB bowl has a rim radius 0.080 and height 0.053.
constexpr double kBowlRadiusM[] = {0.06, 0.085}, kBowlHeightM[] = {0.045, 0.07};
// Mug bodies (the handle is not a surface of revolution): the YCB mug r 0.040, h 0.082.
constexpr double kMugRadiusM[] = {0.035, 0.045}, kMugHeightM[] = {0.08, 0.11};
// Vases (belly radius, height): around tabletop/lathes' vase (0.05, 0.19).
constexpr double kVaseRadiusM[] = {0.042, 0.06}, kVaseHeightM[] = {0.16, 0.23};
// Bottles (body radius, height): a 0.5 l PET bottle r 0.0325 h 0.20 .. a 1 l bottle r 0.04 h 0.26.
constexpr double kBottleRadiusM[] = {0.03, 0.04}, kBottleHeightM[] = {0.18, 0.26};
// Bowls, mugs and vases have 4 mm walls (as in tabletop/lathes and tabletop/mixed); bottles are closed.
constexpr double kWallM = 0.004;

// Lathe profiles as [radius, height] fractions of the object's radius and height, after the built-in
// scenes' bowl, mug, vase and bottle (tabletop/lathes, tabletop/mixed).
const std::vector<Eigen::Vector2d> kBowlProfile = {{0, 0}, {0.5625, 0}, {0.875, 0.583}, {1, 1}};
const std::vector<Eigen::Vector2d> kMugProfile = {{0, 0}, {1, 0}, {1.05, 0.5}, {1.075, 1}};
const std::vector<Eigen::Vector2d> kVaseProfile = {{0, 0}, {0.7, 0}, {1, 0.316}, {0.9, 0.632}, {0.6, 0.895}, {0.64, 1}};
const std::vector<Eigen::Vector2d> kBottleProfile = {{0, 0}, {1, 0}, {1, 0.65}, {0.556, 0.85}, {0.389, 1}, {0, 1}};

double Draw(core::Rng& rng, const double (&range)[2]) { return rng.Uniform(range[0], range[1]); }

ObjectSpec Lathe(const std::string& name, const std::vector<Eigen::Vector2d>& unit, double radius, double height,
                 double thickness) {
  ObjectSpec o;
  o.name = name;
  o.shape = Shape::kLathe;
  for (const auto& rh : unit) o.profile.emplace_back(rh.x() * radius, rh.y() * height);
  o.thickness = thickness;
  return o;
}

}  // namespace

SupportSpec Table() {
  SupportSpec table;
  table.size = Eigen::Vector3d(kTableLengthM, kTableDepthM, kTableThicknessM);
  table.height = kTableHeightM;
  return table;
}

// A lathed object of a drawn radius and height. The height is drawn first: the order GCC evaluated
// the two draws in when they were Lathe's arguments (an order C++ leaves unspecified, and clang's was
// the other, so the same seed gave another scene), kept so that each seed gives its scene as before.
ObjectSpec DrawLathe(core::Rng& rng, const std::string& name, const std::vector<Eigen::Vector2d>& unit,
                     const double (&radius_m)[2], const double (&height_m)[2], double wall_m) {
  const double height = Draw(rng, height_m);
  const double radius = Draw(rng, radius_m);
  return Lathe(name, unit, radius, height, wall_m);
}

ObjectSpec DrawObject(core::Rng& rng, int index) {
  const std::string n = "_" + std::to_string(index);
  switch (rng.UniformInt(3)) {
    case 0: {
      ObjectSpec o;
      o.name = "box" + n;
      o.shape = Shape::kBox;
      const double length = Draw(rng, kBoxLengthM);
      const double width = rng.Uniform(kBoxWidthM[0], std::min(kBoxWidthM[1], length));
      o.size = Eigen::Vector3d(length, width, Draw(rng, kBoxHeightM));
      return o;
    }
    case 1: {
      ObjectSpec o;
      o.name = "can" + n;
      o.shape = Shape::kCylinder;
      o.radius = Draw(rng, kCanRadiusM);
      o.height = Draw(rng, kCanHeightM);
      return o;
    }
    default:
      switch (rng.UniformInt(4)) {
        case 0: return DrawLathe(rng, "bowl" + n, kBowlProfile, kBowlRadiusM, kBowlHeightM, kWallM);
        case 1: return DrawLathe(rng, "mug" + n, kMugProfile, kMugRadiusM, kMugHeightM, kWallM);
        case 2: return DrawLathe(rng, "vase" + n, kVaseProfile, kVaseRadiusM, kVaseHeightM, kWallM);
        default: return DrawLathe(rng, "bottle" + n, kBottleProfile, kBottleRadiusM, kBottleHeightM, 0.0);
      }
  }
}

bool View::Sees(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d v = p_W - eye;
  const double z = v.dot(forward), range = v.norm();
  return z > 0 && range >= min_range && range <= max_range &&
         std::abs(v.dot(right)) <= z * (kHalfWidthPx - kImageMarginPx) / kFocalPx &&
         std::abs(v.dot(up)) <= z * (kHalfHeightPx - kImageMarginPx) / kFocalPx;
}

View PlaceSensor(core::Rng& rng, double min_range_m, double max_range_m, SensorSpec& sensor) {
  const double pitch = rng.Uniform(kMinPitchDeg, kMaxPitchDeg) * M_PI / 180.0;
  const double azimuth = rng.Uniform(-kMaxAzimuthDeg, kMaxAzimuthDeg) * M_PI / 180.0;
  const Eigen::Vector3d look_at(0, 0, kTableHeightM + kLookAtAboveTableM);
  const Eigen::Vector3d back(std::sin(azimuth), -std::cos(azimuth), 0);
  sensor.model = "kinect_v1";
  sensor.look_at = look_at;
  sensor.position = look_at + kViewDistanceM * (std::cos(pitch) * back + std::sin(pitch) * Eigen::Vector3d::UnitZ());
  View view;
  view.eye = sensor.position;
  view.forward = (look_at - view.eye).normalized();
  view.right = view.forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  view.up = view.right.cross(view.forward);
  view.min_range = min_range_m;
  view.max_range = max_range_m;
  return view;
}

}  // namespace internal

namespace {
using namespace internal;

constexpr double kBoundaryStepM = 0.002;  // footprint outlines are sampled this finely
constexpr int kPlacementTries = 1000;     // random positions tried per object
constexpr int kSceneTries = 50;           // fresh draws of the whole scene before giving up

// What an object covers on the table: a rotated rectangle (a box) or a disc (the rest).
struct Footprint {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;
  Eigen::Vector2d half_size = Eigen::Vector2d::Zero();  // box
  double radius = 0.0;                                  // disc (0 for a box)
  double height = 0.0;                                  // of the object

  // Signed distance of a table point from the footprint's outline (negative inside).
  double SignedDistance(const Eigen::Vector2d& p) const {
    if (radius > 0) return (p - center).norm() - radius;
    const Eigen::Vector2d q = Eigen::Rotation2Dd(-yaw_rad) * (p - center);
    const Eigen::Vector2d d = q.cwiseAbs() - half_size;
    return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
  }
  // Points along the outline, at most kBoundaryStepM apart (a box's corners among them).
  std::vector<Eigen::Vector2d> Outline() const {
    std::vector<Eigen::Vector2d> pts;
    if (radius > 0) {
      const int n = static_cast<int>(std::ceil(2 * M_PI * radius / kBoundaryStepM));
      for (int i = 0; i < n; ++i) {
        const double a = 2 * M_PI * i / n;
        pts.push_back(center + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
      }
      return pts;
    }
    const Eigen::Rotation2Dd R(yaw_rad);
    const Eigen::Vector2d c[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d a = c[k].cwiseProduct(half_size), b = c[(k + 1) % 4].cwiseProduct(half_size);
      const int n = static_cast<int>(std::ceil((b - a).norm() / kBoundaryStepM));
      for (int i = 0; i < n; ++i) pts.push_back(center + R * (a + (b - a) * (static_cast<double>(i) / n)));
    }
    return pts;
  }
};

Footprint FootprintOf(const ObjectSpec& o) {
  Footprint f;
  f.center = o.position_xy;
  f.yaw_rad = o.yaw_deg * M_PI / 180.0;
  switch (o.shape) {
    case Shape::kBox:
      f.half_size = 0.5 * o.size.head<2>();
      f.height = o.size.z();
      break;
    case Shape::kCylinder:
      f.radius = o.radius;
      f.height = o.height;
      break;
    default:  // lathes: the widest radius of the profile (a thin wall lies inside it)
      for (const auto& rh : o.profile) {
        f.radius = std::max(f.radius, rh.x());
        f.height = std::max(f.height, rh.y());
      }
  }
  return f;
}

// Distance between two footprints' outlines, negative when they overlap (for convex footprints, the
// least signed distance of either's outline points from the other).
double Gap(const Footprint& a, const Footprint& b) {
  double gap = std::numeric_limits<double>::infinity();
  for (const auto& p : a.Outline()) gap = std::min(gap, b.SignedDistance(p));
  for (const auto& p : b.Outline()) gap = std::min(gap, a.SignedDistance(p));
  return gap;
}

// Whether an object standing on the table with this footprint is on the table (with the margin) and
// wholly in view and in range: its outline at its base and at its top height (range and image
// position reach their extremes there, the sensor being above every object and off the table).
bool Placeable(const Footprint& f, const View& view) {
  for (const auto& p : f.Outline()) {
    if (std::abs(p.x()) > kTableLengthM / 2 - kTableMarginM || std::abs(p.y()) > kTableDepthM / 2 - kTableMarginM)
      return false;
    for (double z : {kTableHeightM, kTableHeightM + f.height})
      if (!view.Sees(Eigen::Vector3d(p.x(), p.y(), z))) return false;
  }
  return true;
}

// One attempt at a scene: the sensor, the object count, then each object at random positions until
// one fits. Fails (no value) when an object finds no place.
std::optional<SceneSpec> TryScene(const TabletopOptions& options, core::Rng& rng) {
  SceneSpec spec;
  spec.support = Table();
  const View view = PlaceSensor(rng, options.min_range_m, options.max_range_m, spec.sensor);

  const int count = options.min_objects +
                    static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(options.max_objects - options.min_objects + 1)));
  std::vector<Footprint> placed;
  for (int i = 0; i < count; ++i) {
    ObjectSpec o = DrawObject(rng, i);
    o.on_support = true;
    bool ok = false;
    for (int t = 0; t < kPlacementTries && !ok; ++t) {
      // y before x: GCC's order when both were the constructor's arguments (DrawLathe).
      const double y = rng.Uniform(-kTableDepthM / 2, kTableDepthM / 2);
      const double x = rng.Uniform(-kTableLengthM / 2, kTableLengthM / 2);
      o.position_xy = Eigen::Vector2d(x, y);
      o.yaw_deg = rng.Uniform(0.0, 360.0);
      const Footprint f = FootprintOf(o);
      ok = Placeable(f, view) &&
           std::all_of(placed.begin(), placed.end(), [&](const Footprint& g) { return Gap(f, g) >= options.min_gap_m; });
      if (ok) placed.push_back(f);
    }
    if (!ok) return std::nullopt;
    spec.objects.push_back(std::move(o));
  }
  return spec;
}

}  // namespace

Status TabletopOptions::Validate() const {
  if (min_objects < 1 || max_objects < min_objects)
    return Status::Fail("TabletopOptions: need 1 <= min_objects <= max_objects, got " + std::to_string(min_objects) +
                        " and " + std::to_string(max_objects));
  if (!(min_gap_m >= 0) || !std::isfinite(min_gap_m))
    return Status::Fail("TabletopOptions: min_gap_m must be a finite distance >= 0, got " + std::to_string(min_gap_m));
  if (!(min_range_m > 0) || !(max_range_m > min_range_m) || !std::isfinite(max_range_m))
    return Status::Fail("TabletopOptions: need 0 < min_range_m < max_range_m, got " + std::to_string(min_range_m) +
                        " and " + std::to_string(max_range_m));
  return Status::Ok();
}

Result<SceneSpec> GenerateTabletop(const TabletopOptions& options, std::uint64_t seed) {
  if (Status s = options.Validate(); !s) return s;
  core::Rng rng(seed);
  for (int attempt = 0; attempt < kSceneTries; ++attempt) {
    if (auto spec = TryScene(options, rng)) {
      spec->name = "tabletop-" + std::to_string(seed);
      spec->source = kGeneratedTabletopPrefix + std::to_string(seed);
      return std::move(*spec);
    }
  }
  return Status::Fail(std::string(kGeneratedTabletopPrefix) + std::to_string(seed) + ": no arrangement of " +
                      std::to_string(options.min_objects) + "-" + std::to_string(options.max_objects) +
                      " objects found in " + std::to_string(kSceneTries) + " attempts (min_gap_m " +
                      std::to_string(options.min_gap_m) + ", range " + std::to_string(options.min_range_m) + "-" +
                      std::to_string(options.max_range_m) + " m)");
}

bool IsGeneratedSceneName(const std::string& name) { return name.rfind("generated/", 0) == 0; }

Result<std::uint64_t> internal::ParseSeed(const std::string& name, const std::string& seed, const std::string& example) {
  const bool digits = !seed.empty() && seed.size() <= 20 &&
                      std::all_of(seed.begin(), seed.end(), [](char c) { return c >= '0' && c <= '9'; });
  // 18446744073709551615 is the largest seed; a 20-digit string above it does not fit.
  if (!digits || (seed.size() == 20 && seed > "18446744073709551615"))
    return Status::Fail(name + ": the seed '" + seed + "' is not a decimal integer in [0, 2^64) (e.g. " + example + ")");
  return static_cast<std::uint64_t>(std::stoull(seed));
}

Result<SceneSpec> GeneratedSceneSpec(const std::string& name) {
  const std::string prefix = kGeneratedTabletopPrefix;
  if (name.rfind(kSettledTabletopPrefix, 0) == 0) return SettledSceneSpec(name);
  if (name.rfind(prefix, 0) != 0)
    return Status::Fail(name + ": unknown generated scene (expected " + prefix + "<seed>, e.g. " + prefix + "7, or " +
                        kSettledTabletopPrefix + "<seed>[-n<objects>], e.g. " + kSettledTabletopPrefix + "3-n6)");
  const auto seed = ParseSeed(name, name.substr(prefix.size()), prefix + "7");
  if (!seed.ok()) return seed.status();
  return GenerateTabletop(TabletopOptions{}, seed.value());
}

}  // namespace s2g::scenes
