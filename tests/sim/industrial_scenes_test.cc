// The industrial scenes of the supervised-modeling paper (scenes/library/industrial/), scanned as
// their files say (the Sandia structured-light scanner from their two sensor.views, seed 1): every
// face or part the paper models is seen by both views with thousands of returns, and the part field
// says which face a return hit.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <map>
#include <string>
#include <utility>

#include "kinect_scan.h"
#include "s2g/sim/multi_view.h"

namespace s2g::sim {
namespace {

struct Seen {
  scenes::Scene scene;
  Scan scan;
  /// Returns per (label, part) and per (label, part, view).
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> by_part;
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>, int> by_view;
};

Seen ScanIndustrial(const std::string& name) {
  Seen s{testing::BuiltInScene("industrial/" + name), {}, {}, {}};
  EXPECT_EQ(s.scene.sensor.model, "sandia_sl");
  EXPECT_EQ(s.scene.sensor.views.size(), 2u);
  MultiViewOptions mv;
  for (const auto& v : s.scene.sensor.views) mv.views.push_back(SensorPose(v));
  mv.scan.seed = 1;
  s.scan = ScanViews(s.scene, SceneRaycaster(s.scene), *MakeSceneSensor(s.scene, "").value(), mv);
  const core::PointCloud& c = s.scan.cloud;
  EXPECT_EQ(c.part.size(), c.size());
  EXPECT_EQ(c.view.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    ++s.by_part[{c.label[i], c.part[i]}];
    ++s.by_view[{c.label[i], c.part[i], c.view[i]}];
  }
  for (const auto& [lp, n] : s.by_part) {
    const scenes::SceneObject* o = s.scene.FindObject(lp.first);
    std::cout << name << ": " << (o ? o->name : lp.first == core::kLabelSupport ? "support" : "background") << " (label "
              << lp.first << ") part " << lp.second << ": " << n << " returns (views "
              << s.by_view[{lp.first, lp.second, 0}] << " + " << s.by_view[{lp.first, lp.second, 1}] << ")\n";
  }
  return s;
}

std::uint32_t LabelOf(const scenes::Scene& scene, const std::string& name) {
  for (const auto& o : scene.objects)
    if (o.name == name) return o.label;
  ADD_FAILURE() << "no object " << name;
  return 0;
}

// Box faces (PointCloud::part): 0 -x, 1 +x, 2 -y, 3 +y, 4 -z, 5 +z; cylinder side 0, bottom 1,
// top 2; terrain 0.
constexpr std::uint32_t kMinusX = 0, kPlusX = 1, kMinusY = 2, kPlusY = 3, kBottom = 4, kTop = 5, kSide = 0;

// Distance of p from the surface of part `part` of a box (its face's plane), a cylinder (side:
// from the curved surface, caps: from their plane) or a terrain (vertically from its heights).
double PartDistance(const scenes::Scene& scene, std::uint32_t label, std::uint32_t part, const Eigen::Vector3d& p) {
  if (label == core::kLabelSupport || std::holds_alternative<core::Box>(scene.FindObject(label)->primitive)) {
    const core::Box& b = label == core::kLabelSupport ? *scene.support : std::get<core::Box>(scene.FindObject(label)->primitive);
    const Eigen::Vector3d local = b.rotation.transpose() * (p - b.center);
    const int axis = static_cast<int>(part / 2);
    return std::abs(local[axis] - (part % 2 ? 0.5 : -0.5) * b.size[axis]);
  }
  const scenes::SceneObject& o = *scene.FindObject(label);
  if (o.terrain) {
    const scenes::HeightField& h = *o.terrain;
    const Eigen::Vector3d p_O = o.X_WO.inverse() * p;  // its skirts' returns are measured from the rim
    return std::abs(p_O.z() - h.At(std::clamp(p_O.x(), h.x0, h.x0 + (h.z.rows() - 1) * h.dx),
                                   std::clamp(p_O.y(), h.y0, h.y0 + (h.z.cols() - 1) * h.dy)));
  }
  const auto& c = std::get<core::Cylinder>(o.primitive);
  const double t = c.axis.dot(p - c.center);
  if (part == 1) return std::abs(t + 0.5 * c.height);
  if (part == 2) return std::abs(t - 0.5 * c.height);
  return std::abs((p - c.center - t * c.axis).norm() - c.radius);
}

// Each (label, part, fewest) is seen by both views at least `fewest` times each; every return of the
// scan hits one of them (no other part is in view) and lies on that part's surface: `min_on_part` of
// them within kOnPartM (the rest: the scanner's reflectance artifacts, scattered 3 cm along the ray,
// and the far floor of the second view, moved by its registration's rotation).
constexpr double kOnPartM = 0.015;  // 4 mm noise (sandia_sl.yaml), 2 mm / 0.2 deg registration: ~3 sigma
void ExpectSeen(const Seen& s, const std::vector<std::tuple<std::uint32_t, std::uint32_t, int>>& parts,
                double min_on_part = 0.97) {
  for (const auto& [label, part, fewest] : parts)
    for (std::uint32_t view : {0u, 1u}) {
      const auto it = s.by_view.find({label, part, view});
      EXPECT_GE(it == s.by_view.end() ? 0 : it->second, fewest) << "label " << label << " part " << part << " view " << view;
    }
  const core::PointCloud& c = s.scan.cloud;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> on;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto lp = std::make_pair(c.label[i], c.part[i]);
    const bool listed = std::any_of(parts.begin(), parts.end(), [&](const auto& q) {
      return std::get<0>(q) == lp.first && std::get<1>(q) == lp.second;
    });
    if (!listed) continue;
    on[lp] += PartDistance(s.scene, lp.first, lp.second, c.xyz.col(static_cast<Eigen::Index>(i)).cast<double>()) < kOnPartM;
  }
  int listed_total = 0;
  for (const auto& [label, part, fewest] : parts) {
    const int n = s.by_part.count({label, part}) ? s.by_part.at({label, part}) : 0;
    listed_total += n;
    const double fraction = n ? 1.0 * on[{label, part}] / n : 0.0;
    std::cout << "label " << label << " part " << part << ": " << fraction * 100 << "% within " << kOnPartM * 1000
              << " mm of its surface\n";
    EXPECT_GE(fraction, min_on_part) << "label " << label << " part " << part;
  }
  EXPECT_EQ(listed_total, static_cast<int>(c.size())) << "returns on parts that should not be in view";
}

// Example 1: both views see the floor, both walls and both pipes (side by side, neither hiding the
// other).
TEST(sim_IndustrialScenes, CornerPipesBothViewsSeeTheFloorBothWallsAndBothPipes) {
  const Seen s = ScanIndustrial("corner_pipes");
  const auto& sc = s.scene;
  // Measured per view (seed 1): floor 13249 / 13960, wall_x 40941 / 30198, wall_y 33790 / 40957,
  // pipe_a 5238 / 4960, pipe_b 4291 / 5251; the limits are 80% of the fewer.
  ExpectSeen(s, {{LabelOf(sc, "floor"), kTop, 10600},
                 {LabelOf(sc, "wall_x"), kPlusX, 24000},
                 {LabelOf(sc, "wall_y"), kPlusY, 27000},
                 {LabelOf(sc, "pipe_a"), kSide, 4000},
                 {LabelOf(sc, "pipe_b"), kSide, 3400}});
}

// Figure 1: the box's two sides in view and its top, and the floor along the bottom edge of each
// side running on past both of its ends (the "wing points" a side plane's segmentation band meets).
TEST(sim_IndustrialScenes, BoxOnFloorShowsTwoSidesTheTopAndFloorWingsPastEachSide) {
  const Seen s = ScanIndustrial("box_on_floor");
  const std::uint32_t box = LabelOf(s.scene, "box");
  // Measured per view (seed 1): +x 4734 / 1581, +y 2724 / 6828, top 2826 / 2798, floor 64599 / 64155.
  // 93.7% of the floor's returns within 15 mm of it (the rest: the far floor, 4 m off, in view 1).
  ExpectSeen(s, {{box, kPlusX, 1250}, {box, kPlusY, 2150}, {box, kTop, 2250}, {core::kLabelSupport, kTop, 51000}},
             0.92);
  // Floor returns within 2 cm of each visible side's plane, 0.1-0.5 m past either end of that side.
  const core::Box& b = std::get<core::Box>(s.scene.objects[0].primitive);
  const core::PointCloud& c = s.scan.cloud;
  for (int axis : {0, 1}) {
    const int along = 1 - axis;
    int before = 0, after = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (c.label[i] != core::kLabelSupport) continue;
      const Eigen::Vector3d p = c.xyz.col(static_cast<Eigen::Index>(i)).cast<double>();
      if (std::abs(p[axis] - 0.5 * b.size[axis]) > 0.02) continue;
      const double past = std::abs(p[along]) - 0.5 * b.size[along];
      if (past < 0.1 || past > 0.5) continue;
      (p[along] < 0 ? before : after)++;
    }
    std::cout << "floor wing along the +" << "xy"[axis] << " side: " << before << " and " << after << " returns\n";
    // Measured: 377 and 860 along +x, 324 and 833 along +y.
    EXPECT_GE(before, axis == 0 ? 300 : 260) << axis;
    EXPECT_GE(after, axis == 0 ? 690 : 660) << axis;
  }
}

// Three faces of the crate are in view (top, +x and +y) and no other: -x and -y face the walls.
TEST(sim_IndustrialScenes, CrateCornerShowsExactlyThreeFacesOfTheCrate) {
  const Seen s = ScanIndustrial("crate_corner");
  const auto& sc = s.scene;
  const std::uint32_t crate = LabelOf(sc, "crate");
  // Measured per view (seed 1): +x 4110 / 1324, +y 2366 / 5458, top 3976 / 3763; floor 28466 / 29013,
  // wall_x 27896 / 30217, wall_y 32767 / 30023.
  ExpectSeen(s, {{crate, kPlusX, 1050},
                 {crate, kPlusY, 1900},
                 {crate, kTop, 3000},
                 {core::kLabelSupport, kTop, 22700},
                 {LabelOf(sc, "wall_x"), kPlusX, 22300},
                 {LabelOf(sc, "wall_y"), kPlusY, 24000}});
  for (std::uint32_t hidden : {kMinusX, kMinusY, kBottom}) EXPECT_EQ(s.by_part.count({crate, hidden}), 0u) << hidden;
}

// Example 2: the terrain, the boards' tops and the drum's side are seen by both views; the boards'
// edges and the drum's ends by one or both.
TEST(sim_IndustrialScenes, VermiculitePitShowsTheFillTheBoardsAndTheDrum) {
  const Seen s = ScanIndustrial("vermiculite_pit");
  const auto& sc = s.scene;
  const std::uint32_t a = LabelOf(sc, "board_a"), b = LabelOf(sc, "board_b"), drum = LabelOf(sc, "drum");
  // Measured per view (seed 1): pit 53766 / 52297, board_a top 2986 / 1984, board_b top 2994 / 4525,
  // drum side 3798 / 4908; edges and ends 59-475 in one or both views.
  ExpectSeen(s, {{LabelOf(sc, "pit"), 0, 41800},
                 {a, kTop, 1600},
                 {b, kTop, 2400},
                 {drum, kSide, 3000},
                 {a, kMinusX, 0},
                 {a, kMinusY, 160},
                 {b, kPlusX, 0},
                 {b, kMinusY, 130},
                 {drum, 1, 0},
                 {drum, 2, 0}},
             0.95);  // 96.8% of the pit's returns measured (the rest: its skirts' and the far rim's)
}

}  // namespace
}  // namespace s2g::sim
