// Supervised modeling (the Sandia method, modeling/supervised.h) on the industrial scenes of its
// paper, with seeds from the simulated supervisor (eval/supervisor.h), scanned as sandia_scan.h says.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <array>
#include <filesystem>
#include <map>
#include <set>

#include "kinect_scan.h"
#include "sandia_scan.h"
#include "s2g/core/rng.h"
#include "s2g/eval/experiment.h"
#include "s2g/eval/supervisor.h"
#include "s2g/modeling/supervised.h"
#include "s2g/sim/multi_view.h"
#include "test_paths.h"

namespace s2g::eval {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

struct SupervisedRun {
  scenes::Scene scene;
  core::PointCloud scan;
  Supervision sup;
  modeling::SupervisedResult result;
  const modeling::ModeledObject* Find(const std::string& id) const {
    for (const auto& o : result.world.objects)
      if (o.id == id) return &o;
    return nullptr;
  }
  const SupervisedTarget& Target(const std::string& id) const {
    for (const auto& t : sup.targets)
      if (t.id == id) return t;
    throw std::runtime_error("no target " + id);
  }
};

SupervisedRun Supervised(const std::string& name, SupervisorOptions so = {}, modeling::SupervisedOptions mo = {}) {
  SupervisedRun r{testing::BuiltInScene("industrial/" + name), {}, {}, {}};
  r.scan = testing::SandiaScan(r.scene, 1);
  r.sup = Supervise(r.scene, r.scan, so).value();
  r.result = modeling::ModelSupervised(r.scan, r.sup.seeds, mo);
  for (const auto& st : r.result.steps)
    std::cout << "  " << st.op << " " << st.id << ": " << (st.status.ok() ? st.summary : st.status.message()) << "\n";
  return r;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) / kDeg;
}

const modeling::BoundedPlane& PlaneOf(const modeling::ModeledObject* o) {
  EXPECT_NE(o, nullptr);
  return std::get<modeling::BoundedPlane>(o->params);
}

TEST(eval_Supervised, CornerPipesPlanesPipesCornerAndFloorContact) {
  const SupervisedRun r = Supervised("corner_pipes");
  for (const auto& st : r.result.steps) EXPECT_TRUE(st.status.ok()) << st.status.message();
  // Plane normals within 0.5 degrees.
  for (const char* id : {"floor+z", "wall_x+x", "wall_y+y"}) {
    const double err = AngleDeg(PlaneOf(r.Find(id)).plane.normal, r.Target(id).plane.normal);
    std::cout << id << ": normal off by " << err << " deg\n";
    EXPECT_LT(err, 0.5) << id;   // the issue's bound
    EXPECT_LT(err, 0.15) << id;  // measured 0.06-0.11
  }
  // Pipe radii within 2 mm, axes within 1 degree; their bottoms on the floor within 1 mm.
  for (const char* id : {"pipe_a", "pipe_b"}) {
    const auto* o = r.Find(id);
    ASSERT_NE(o, nullptr) << id;
    const auto& c = std::get<core::Cylinder>(o->params);
    const auto& gt = r.Target(id).cylinder;
    const double dr = (c.radius - gt.radius) * 1e3, da = AngleDeg(c.axis, gt.axis);
    // The bottom end of every sector of the height boundary, against the true floor z = 0.
    const Eigen::Vector3d ux = core::AnyOrthogonal(c.axis), uy = c.axis.cross(ux);
    const int n = static_cast<int>(o->height_boundary.size());
    double worst = 0;
    for (int k = 0; k < n; ++k) {
      const double a = (k + 0.5) * 2 * M_PI / n - M_PI;
      const Eigen::Vector3d p = c.center + c.radius * (std::cos(a) * ux + std::sin(a) * uy) + o->height_boundary[k][0] * c.axis;
      worst = std::max(worst, std::abs(p.z()));
    }
    std::cout << id << ": radius " << dr << " mm, axis " << da << " deg, bottom off the floor by up to " << worst * 1e3
              << " mm, visible fraction " << o->visible_fraction << "\n";
    EXPECT_LT(std::abs(dr), 1.0) << id;  // the issue's 2 mm; measured 0.6-0.7
    EXPECT_LT(da, 0.15) << id;           // the issue's 1 degree; measured 0.08-0.09
    EXPECT_LT(worst, 0.8e-3) << id;      // the issue's 1 mm; measured 0.48-0.62
    // Two views about 90 degrees apart see a little over half of a pipe's side: measured 0.53-0.59.
    EXPECT_GT(o->visible_fraction, 0.48) << id;
    EXPECT_LT(o->visible_fraction, 0.65) << id;
  }
  // The corner of the room: the three modeled planes meet within 5 mm of (0, 0, 0).
  const auto corner = modeling::IntersectPlanes(PlaneOf(r.Find("floor+z")).plane, PlaneOf(r.Find("wall_x+x")).plane,
                                                PlaneOf(r.Find("wall_y+y")).plane);
  ASSERT_TRUE(corner);
  std::cout << "corner off by " << corner->norm() * 1e3 << " mm\n";
  EXPECT_LT(corner->norm(), 3.5e-3);  // the issue's 5 mm; measured 2.5
}

// The largest distance between the bounded plane's extent along the true face's axes and the face's.
double ExtentError(const modeling::BoundedPlane& p, const SupervisedTarget& t) {
  double lo_u = INFINITY, hi_u = -INFINITY, lo_v = INFINITY, hi_v = -INFINITY;
  for (const auto& b : p.boundary) {
    const Eigen::Vector3d w = b - t.face_center;
    lo_u = std::min(lo_u, w.dot(t.face_u)), hi_u = std::max(hi_u, w.dot(t.face_u));
    lo_v = std::min(lo_v, w.dot(t.face_v)), hi_v = std::max(hi_v, w.dot(t.face_v));
  }
  return std::max({std::abs(lo_u + 0.5 * t.face_size.x()), std::abs(hi_u - 0.5 * t.face_size.x()),
                   std::abs(lo_v + 0.5 * t.face_size.y()), std::abs(hi_v - 0.5 * t.face_size.y())});
}

TEST(eval_Supervised, BoxOnFloorWingRemovalKeepsTheSidePlaneToItsFace) {
  SupervisorOptions so;
  so.build = false;  // the plane operation alone: intersections would cut the wings off too
  modeling::SupervisedOptions without;
  without.remove_wings = false;
  const SupervisedRun with_wings = Supervised("box_on_floor", so), no_wings = Supervised("box_on_floor", so, without);
  for (const char* id : {"box+x", "box+y"}) {
    const double with = ExtentError(PlaneOf(with_wings.Find(id)), with_wings.Target(id));
    const double none = ExtentError(PlaneOf(no_wings.Find(id)), no_wings.Target(id));
    std::cout << id << ": extent off by " << with * 1e3 << " mm with wing removal, " << none * 1e3 << " mm without\n";
    EXPECT_LT(with, 0.009) << id;     // the issue's 1 cm; measured 7.6-7.7 mm
    EXPECT_GT(none, 2.5 * with) << id;  // measured 19.8 and 38.7 mm without
  }
}

TEST(eval_Supervised, CrateCornerBoxFromThreePlanes) {
  const SupervisedRun r = Supervised("crate_corner");
  const auto* crate = r.Find("crate_box");
  ASSERT_NE(crate, nullptr);
  const auto& box = std::get<core::Box>(crate->params);
  const auto* gt = std::get_if<core::Box>(&r.scene.objects[2].primitive);
  ASSERT_NE(gt, nullptr);
  // Match the axes: each modeled axis to the true one most parallel to it.
  for (int k = 0; k < 3; ++k) {
    int best = 0;
    for (int j = 1; j < 3; ++j)
      if (std::abs(box.rotation.col(k).dot(gt->rotation.col(j))) > std::abs(box.rotation.col(k).dot(gt->rotation.col(best)))) best = j;
    const double err = (box.size[k] - gt->size[best]) * 1e3;
    std::cout << "crate axis " << k << ": " << box.size[k] * 1e3 << " mm, true " << gt->size[best] * 1e3 << " mm (" << err << ")\n";
    EXPECT_LT(std::abs(err), 5.0) << k;  // the issue's bound; measured +4.2, +3.4, -0.2
  }
  std::cout << "crate centre off by " << (box.center - gt->center).norm() * 1e3 << " mm\n";
}

TEST(eval_Supervised, VermiculitePitRandomSurfaceFollowsTheTerrain) {
  const SupervisedRun r = Supervised("vermiculite_pit");
  for (const auto& st : r.result.steps) EXPECT_TRUE(st.status.ok()) << st.status.message();
  const auto* pit = r.Find("pit");
  ASSERT_NE(pit, nullptr);
  const scenes::SceneObject* gt = nullptr;
  for (const auto& o : r.scene.objects)
    if (o.terrain) gt = &o;
  ASSERT_NE(gt, nullptr);
  // Height errors against the true terrain: at the surface's vertices (the scan points it joins) and at
  // its triangles' centroids, area-weighted (where it interpolates), but for the skirts that join the
  // primitives' outlines.
  const core::Pose X_OW = gt->X_WO.inverse();
  auto error = [&](const Eigen::Vector3d& p_W) {
    const Eigen::Vector3d p = X_OW * p_W;
    return p.z() - gt->terrain->At(p.x(), p.y());
  };
  // The first fit_inliers vertices are scan points; the primitives' outlines follow.
  const core::TriangleMesh& m = pit->mesh;
  const auto scan_vertices = static_cast<int>(pit->fit_inliers);
  std::vector<bool> used(m.num_vertices(), false);
  std::set<std::pair<int, int>> edges;
  double ss_faces = 0, area = 0;
  for (Eigen::Index f = 0; f < m.faces.cols(); ++f) {
    for (int k = 0; k < 3; ++k) {
      used[static_cast<std::size_t>(m.faces(k, f))] = true;
      const int a = m.faces(k, f), b = m.faces((k + 1) % 3, f);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
    if (m.faces.col(f).maxCoeff() >= scan_vertices) continue;  // a skirt up to a primitive's outline
    const Eigen::Vector3d a = m.vertices.col(m.faces(0, f)), b = m.vertices.col(m.faces(1, f)), c = m.vertices.col(m.faces(2, f));
    const double A = 0.5 * (b - a).cross(c - a).norm();
    ss_faces += A * std::pow(error((a + b + c) / 3), 2);
    area += A;
  }
  double ss_vertices = 0;
  std::size_t n = 0;
  for (int v = 0; v < scan_vertices; ++v)
    if (used[static_cast<std::size_t>(v)]) ss_vertices += std::pow(error(m.vertices.col(v)), 2), ++n;
  // The boards and the drum meet it without gaps: every step along each one's outline (seen from
  // above) is an edge of the surface's triangles.
  std::map<std::array<double, 3>, int> vertex_at;
  for (Eigen::Index v = 0; v < m.vertices.cols(); ++v) vertex_at[{m.vertices(0, v), m.vertices(1, v), m.vertices(2, v)}] = static_cast<int>(v);
  for (const char* id : {"board_a+z", "board_b+z", "drum"}) {
    const auto* o = r.Find(id);
    ASSERT_NE(o, nullptr) << id;
    const auto outline = modeling::Outline(o->mesh, Eigen::Vector3d::UnitZ(), modeling::kOutlineStepM);
    std::size_t joined = 0;
    for (std::size_t k = 0; k < outline.size(); ++k) {
      const auto& p = outline[k];
      const auto& q = outline[(k + 1) % outline.size()];
      const auto a = vertex_at.find({p.x(), p.y(), p.z()}), b = vertex_at.find({q.x(), q.y(), q.z()});
      joined += a != vertex_at.end() && b != vertex_at.end() && edges.count({std::min(a->second, b->second), std::max(a->second, b->second)});
    }
    std::cout << id << ": " << joined << " of the " << outline.size() << " steps of its outline are edges of the random surface\n";
    EXPECT_EQ(joined, outline.size()) << id;
  }
  const double rms_vertices = std::sqrt(ss_vertices / static_cast<double>(n)), rms_faces = std::sqrt(ss_faces / area);
  // Per view and per true label of the points the surface took.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<double, int>> by;
  for (std::size_t i = 0; i < r.scan.size(); ++i)
    if (r.result.segment[i] == pit->label) {
      auto& e = by[{r.scan.view[i], r.scan.label[i]}];
      e.first += std::pow(error(r.scan.xyz.col(static_cast<Eigen::Index>(i)).cast<double>()), 2), ++e.second;
    }
  for (const auto& [k, e] : by)
    std::cout << "  view " << k.first << " label " << k.second << ": " << e.second << " points, RMS " << std::sqrt(e.first / e.second) * 1e3 << " mm\n";
  constexpr double kSensorNoiseM = 0.004;  // sim/sensors/sandia_sl.yaml: axial_a_m
  std::cout << "pit: " << m.num_faces() << " triangles on " << n << " scan points, RMS height error " << rms_vertices * 1e3
            << " mm at the points, " << rms_faces * 1e3 << " mm over the triangles (sensor noise " << kSensorNoiseM * 1e3 << " mm)\n";
  EXPECT_LT(rms_faces, 1.5 * kSensorNoiseM);      // the issue's bound
  EXPECT_LT(rms_faces, 0.95 * kSensorNoiseM);     // measured 3.3 mm
  EXPECT_LT(rms_vertices, 1.2 * kSensorNoiseM);   // measured 4.3 mm (view 0: 3.3, view 1 registered 2 mm / 0.2° off: 5.1)
}

// Whether a primitive op's model is right: planes within 1 degree and 1 cm (at the face's centre) of
// the true face, cylinders within 5 mm in radius, 2 degrees in axis and 1 cm in axis position (assumed:
// a model a robot could plan on).
bool Correct(const modeling::ModeledObject& o, const SupervisedTarget& t) {
  if (t.kind == SupervisedTarget::Kind::kPlane) {
    const auto* p = std::get_if<modeling::BoundedPlane>(&o.params);
    return p && AngleDeg(p->plane.normal, t.plane.normal) < 1.0 && std::abs(p->plane.SignedDistance(t.face_center)) < 0.01;
  }
  const auto* c = std::get_if<core::Cylinder>(&o.params);
  if (!c) return false;
  const Eigen::Vector3d w = t.cylinder.center - c->center;
  return std::abs(c->radius - t.cylinder.radius) < 0.005 && AngleDeg(c->axis, t.cylinder.axis) < 2.0 &&
         (w - w.dot(c->axis) * c->axis).norm() < 0.01;
}

struct Tally {
  int ops = 0, right = 0, wrong = 0, failed = 0;
  double normal_deg = 0, radius_mm = 0;
  int planes = 0, cylinders = 0;
};

// Runs the supervisor's seed file (primitives only) and scores each operation against its target.
Tally Score(const SupervisedRun& r) {
  Tally t;
  for (const auto& target : r.sup.targets) {
    if (target.kind == SupervisedTarget::Kind::kTerrain) continue;
    ++t.ops;
    // The support's top goes to the support planes (label 1), every other surface to the objects.
    modeling::ModeledObject support;
    const modeling::ModeledObject* o = r.Find(target.id);
    if (!o && target.label == core::kLabelSupport && target.part == 5 && !r.result.world.support_planes.empty()) {
      support.params = r.result.world.support_planes.front().plane;
      o = &support;
    }
    if (!o) {
      ++t.failed;
      continue;
    }
    (Correct(*o, target) ? t.right : t.wrong)++;
    if (const auto* p = std::get_if<modeling::BoundedPlane>(&o->params)) t.normal_deg += AngleDeg(p->plane.normal, target.plane.normal), ++t.planes;
    if (const auto* c = std::get_if<core::Cylinder>(&o->params)) t.radius_mm += std::abs(c->radius - target.cylinder.radius) * 1e3, ++t.cylinders;
  }
  return t;
}

const char* const kIndustrial[] = {"corner_pipes", "box_on_floor", "crate_corner", "vermiculite_pit"};

TEST(eval_Supervised, SeveralSeedsModelTheVisiblePrimitivesAndAccuracyFollowsSeedsAndPickError) {
  // Accuracy against the number of seeds, their layout and the pick error, over the four scenes.
  struct Row {
    int seeds;
    SeedLayout layout;
    double pick_mm;
  };
  const Row rows[] = {{3, SeedLayout::kEven, 0}, {4, SeedLayout::kEven, 0}, {6, SeedLayout::kEven, 0}, {4, SeedLayout::kClustered, 0},
                      {4, SeedLayout::kEven, 5}, {4, SeedLayout::kEven, 20}};
  std::cout << "seeds layout pick_mm  ops right wrong failed  mean_normal_deg mean_radius_mm\n";
  for (const Row& row : rows) {
    Tally all;
    for (const char* name : kIndustrial) {
      SupervisorOptions so;
      so.build = false;
      so.plane_seeds = row.seeds;
      so.layout = row.layout;
      so.pick_error_m = row.pick_mm * 1e-3;
      so.seed = 7;
      const Tally t = Score(Supervised(name, so));
      all.ops += t.ops, all.right += t.right, all.wrong += t.wrong, all.failed += t.failed;
      all.normal_deg += t.normal_deg, all.radius_mm += t.radius_mm, all.planes += t.planes, all.cylinders += t.cylinders;
    }
    std::cout << row.seeds << " " << (row.layout == SeedLayout::kEven ? "even" : "clustered") << " " << row.pick_mm << "  " << all.ops
              << " " << all.right << " " << all.wrong << " " << all.failed << "  " << all.normal_deg / all.planes << " "
              << all.radius_mm / all.cylinders << "\n";
    const double normal = all.normal_deg / all.planes;
    EXPECT_GE(all.right, 0.98 * all.ops);  // the issue: >= 98% of visible primitives; measured 18 of 18 in every row
    if (row.layout == SeedLayout::kEven) EXPECT_LT(normal, 0.16);  // measured 0.11-0.13 degrees
    else EXPECT_GT(normal, 0.2);                                    // clustered seeds: measured 0.22
    EXPECT_LT(all.radius_mm / all.cylinders, 0.6);                 // measured 0.51-0.52 mm
  }
}

TEST(eval_Supervised, OneSeedSucceedsWhereItsNeighboursLieOnTheSurfaceAndOtherwiseSaysSo) {
  // Twenty one-seed picks at random scan points of every visible face and cylinder of the four scenes.
  constexpr int kPicks = 20;
  int on_surface = 0, on_right = 0, off_surface = 0, off_failed = 0, wrong = 0;
  for (const char* name : kIndustrial) {
    SupervisorOptions so;
    so.build = false;
    const SupervisedRun base = Supervised(name, so);
    core::Rng rng(11, 0);
    modeling::SeedFile picks;
    struct Pick {
      const SupervisedTarget* target;
      bool neighbours_on;
    };
    std::vector<Pick> meta;
    Eigen::Matrix3Xd all = base.scan.xyz.cast<double>();
    for (const auto& t : base.sup.targets) {
      if (t.kind == SupervisedTarget::Kind::kTerrain) continue;
      std::vector<int> pts;
      for (std::size_t i = 0; i < base.scan.size(); ++i)
        if (base.scan.label[i] == t.label && base.scan.part[i] == t.part) pts.push_back(static_cast<int>(i));
      const int k = t.kind == SupervisedTarget::Kind::kPlane ? 50 : 100;
      for (int n = 0; n < kPicks; ++n) {
        const int i = pts[static_cast<std::size_t>(rng.Uniform() * pts.size()) % pts.size()];
        const Eigen::Vector3d p = all.col(i);
        // Its k nearest scan points: all on the same surface?
        std::vector<std::pair<double, int>> d;
        for (Eigen::Index j = 0; j < all.cols(); ++j) d.emplace_back((all.col(j) - p).squaredNorm(), static_cast<int>(j));
        std::partial_sort(d.begin(), d.begin() + k, d.end());
        bool on = true;
        for (int m = 0; m < k; ++m) on &= base.scan.label[d[m].second] == t.label && base.scan.part[d[m].second] == t.part;
        modeling::SeedOp op;
        op.kind = t.kind == SupervisedTarget::Kind::kPlane ? modeling::SeedOpKind::kPlane : modeling::SeedOpKind::kCylinder;
        op.id = t.id + "#" + std::to_string(n);
        op.seeds = {p};
        picks.ops.push_back(op);
        meta.push_back({&t, on});
      }
    }
    const auto result = modeling::ModelSupervised(base.scan, picks, {});
    for (std::size_t k = 0; k < picks.ops.size(); ++k) {
      const modeling::ModeledObject* o = nullptr;
      for (const auto& obj : result.world.objects)
        if (obj.id == picks.ops[k].id) o = &obj;
      const bool right = o && Correct(*o, *meta[k].target);
      if (o && !right) {
        ++wrong;
        std::cout << name << " " << picks.ops[k].id << ": wrong model, neighbours " << (meta[k].neighbours_on ? "on" : "off") << " the surface\n";
      }
      if (meta[k].neighbours_on) ++on_surface, on_right += right;
      else ++off_surface, off_failed += !o;
    }
  }
  std::cout << "one seed: " << on_right << " of " << on_surface << " picks whose neighbours lie on the surface modeled right; "
            << off_failed << " of " << off_surface << " others failed with a message; " << wrong << " wrong models\n";
  // The issue: >= 95% and no wrong model. Measured 320 of 328 (97.6%), 19 of the 32 others failed;
  // with other draws of picks (seeds 12 and 13, not tests) 320 of 331 and 310 of 322, none wrong.
  EXPECT_GE(on_right, 0.97 * on_surface);
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(off_surface, 0);  // some picks did land near edges
}

TEST(eval_Supervised, SeedFileErrorsNameOperationAndField) {
  struct Case {
    const char* yaml;
    const char* says;
  };
  const Case cases[] = {
      {"operations:\n  - {op: sphere, id: a, seed: [0, 0, 0]}\n", "unknown operation 'sphere'"},
      {"operations:\n  - {op: plane, seeds: [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}\n", "missing required key 'id'"},
      {"operations:\n  - {op: plane, id: f, seeds: [[0, 0, 0], [1, 0, 0], [2, 0, 0]]}\n", "collinear"},
      {"operations:\n  - {op: plane, id: f, seeds: [[0, 0, 0], [0, 0, 0.0001], [0, 1, 0]]}\n", "coincide"},
      {"operations:\n  - {op: cylinder, id: c, seeds: [[0, 0, 0], [0, 0, 1], [0, 0, 0.5], [0, 0, 0.7]]}\n", "collinear"},
      {"operations:\n  - {op: cylinder, id: c, seeds: [[0, 0, 0], [0, 0, 1]]}\n", "one seed or four"},
      {"operations:\n  - {op: plane, id: f, seed: [0, 0, 0]}\n  - {op: intersect, id: i, planes: [f, g]}\n", "'g' is no earlier"},
      {"operations:\n  - {op: cylinder, id: c, seed: [0, 0, 0]}\n  - {op: corner, id: k, planes: [c, c, c]}\n", "is a cylinder, expected a plane"},
      {"operations:\n  - {op: plane, id: f, seed: [0, 0, 0]}\n  - {op: plane, id: f, seed: [1, 0, 0]}\n", "used by an earlier"},
      {"operations:\n  - {op: plane, id: f, seed: [0, 0, 0], colour: red}\n", "unknown key 'colour'"},
  };
  for (const auto& c : cases) {
    const auto r = modeling::ParseSeedFile(c.yaml, "seeds.yaml");
    ASSERT_FALSE(r.ok()) << c.yaml;
    EXPECT_NE(r.status().message().find(c.says), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find("seeds.yaml:"), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find("operations["), std::string::npos) << r.status().message();
  }
}

TEST(eval_Supervised, SeedFileRoundTrips) {
  const SupervisedRun r = Supervised("crate_corner");
  const auto back = modeling::ParseSeedFile(modeling::SeedFileYaml(r.sup.seeds), "again.yaml");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(modeling::SeedFileYaml(back.value()), modeling::SeedFileYaml(r.sup.seeds));
  EXPECT_EQ(back.value().ops.size(), r.sup.seeds.ops.size());
}

// The issue's comparison as the experiment runner makes it: experiments/industrial.yaml, each scene
// scanned from its two views with view 1 registered 2 mm / 0.2 degrees off and modeled by both
// methods on the same scan. The figures pinned are the ones the README's table gives (measured
// 2026-12-15, the boards and walls 2026-12-25 when they came to be scored in view; tolerances 10% of
// a Chamfer distance, 0.03 of an F-score).
TEST(eval_Supervised, ExperimentRunnerComparesBothMethodsOnTwoViewScans) {
  const auto spec = LoadExperiment(fs::path(S2G_SOURCE_DIR) / "experiments" / "industrial.yaml");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  ASSERT_EQ(spec.value().views, "scene");
  struct Expect {
    const char* scene; const char* object; const char* method; const char* model_type;
    double chamfer_mm, fscore;
  };
  const std::vector<Expect> expected = {
      {"industrial/corner_pipes", "pipe_a", "autonomous", "cylinder", 1.72, 0.941},
      {"industrial/corner_pipes", "pipe_a", "supervised", "cylinder", 2.72, 0.925},
      {"industrial/corner_pipes", "pipe_b", "autonomous", "box", 13.95, 0.411},
      {"industrial/corner_pipes", "pipe_b", "supervised", "cylinder", 7.84, 0.926},
      {"industrial/box_on_floor", "box", "autonomous", "box", 10.25, 0.804},
      {"industrial/box_on_floor", "box", "supervised", "box", 4.21, 0.685},
      {"industrial/crate_corner", "crate", "autonomous", "box", 13.71, 0.387},
      {"industrial/crate_corner", "crate", "supervised", "box", 4.90, 0.487},
      // Boards, walls and floors are scored on the part of them in view (issue 9).
      {"industrial/corner_pipes", "wall_x", "autonomous", "plane", 1.50, 0.984},
      {"industrial/corner_pipes", "wall_x", "supervised", "plane", 1.70, 0.988},
      {"industrial/vermiculite_pit", "board_a", "supervised", "plane", 1.41, 0.921},
      {"industrial/vermiculite_pit", "board_b", "autonomous", "plane", 16.14, 0.321},
      {"industrial/vermiculite_pit", "board_b", "supervised", "plane", 2.26, 0.919},
      {"industrial/vermiculite_pit", "drum", "autonomous", "plane", 75.49, 0.077},
      {"industrial/vermiculite_pit", "drum", "supervised", "cylinder", 8.38, 0.750},
  };
  std::size_t checked = 0;
  std::map<std::string, double> supervised_centre_mm, supervised_size_mm;  // box and crate
  for (const TrialSpec& t : spec.value().Trials()) {
    const TrialOutcome o = RunTrial(t, spec.value());
    ASSERT_TRUE(o.status.ok()) << t.scene << " " << t.method << ": " << o.status.message();
    std::set<std::uint32_t> views(o.scan.cloud.view.begin(), o.scan.cloud.view.end());
    EXPECT_EQ(views, (std::set<std::uint32_t>{0, 1})) << t.scene;
    for (const ObjectMetrics& m : o.metrics.objects) {
      std::cout << t.scene << " " << m.name << " " << t.method << ": " << m.model_type;
      if (m.distances) std::cout << ", Chamfer " << m.distances->chamfer_m * 1e3 << " mm, F@5mm " << m.distances->fscore;
      std::cout << "\n";
      if (m.box && t.method == "supervised")
        supervised_centre_mm[m.name] = m.box->center_m * 1e3, supervised_size_mm[m.name] = m.box->max_abs_size_m * 1e3;
      for (const Expect& e : expected) {
        if (t.scene != e.scene || m.name != e.object || t.method != e.method) continue;
        ++checked;
        EXPECT_EQ(m.model_type, e.model_type) << e.scene << " " << e.object << " " << e.method;
        ASSERT_TRUE(m.distances) << e.scene << " " << e.object << " " << e.method;
        EXPECT_NEAR(m.distances->chamfer_m * 1e3, e.chamfer_mm, 0.1 * e.chamfer_mm) << e.scene << " " << e.object << " " << e.method;
        EXPECT_NEAR(m.distances->fscore, e.fscore, 0.03) << e.scene << " " << e.object << " " << e.method;
      }
    }
  }
  EXPECT_EQ(checked, expected.size());
  // The README's account of the overlaid views: the supervised box's and crate's centres 7.4 and
  // 9.0 mm off, their sizes at most 3.0 and 5.7 mm, with view 1 registered 1.4 mm and 0.27 degrees
  // off (seed 1's draw).
  std::cout << "supervised box centre " << supervised_centre_mm["box"] << " mm, size " << supervised_size_mm["box"] << " mm; crate "
            << supervised_centre_mm["crate"] << ", " << supervised_size_mm["crate"] << " mm\n";
  EXPECT_NEAR(supervised_centre_mm["box"], 7.4, 0.5);
  EXPECT_NEAR(supervised_centre_mm["crate"], 9.0, 0.5);
  EXPECT_NEAR(supervised_size_mm["box"], 3.0, 0.3);
  EXPECT_NEAR(supervised_size_mm["crate"], 5.7, 0.3);
  const scenes::Scene crate = testing::BuiltInScene("industrial/crate_corner");
  sim::MultiViewOptions mv;
  for (const auto& v : crate.sensor.views) mv.views.push_back(sim::SensorPose(v));
  mv.scan.seed = 1;
  const auto errors = sim::RegistrationErrors(mv);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NEAR(errors[1].translation_m.norm() * 1e3, 1.4, 0.05);
  EXPECT_NEAR(errors[1].rotation_rad.norm() / kDeg, 0.27, 0.005);
}

}  // namespace
}  // namespace s2g::eval
