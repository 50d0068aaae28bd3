#include "s2g/modeling/export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "s2g/core/io.h"
#include "plane_geometry.h"

namespace s2g::modeling {
namespace fs = std::filesystem;
using core::Status;

namespace {
// Nine significant digits (5e-9 relative): positions and angles round-trip to well under a micrometre.
std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v == 0.0 ? 0.0 : v);  // no "-0"
  return b;
}
std::string Join(const Eigen::Vector3d& v, const char* sep) { return Num(v.x()) + sep + Num(v.y()) + sep + Num(v.z()); }
std::string Xyz(const Eigen::Vector3d& v) { return Join(v, " "); }
std::string YamlVec(const Eigen::Vector3d& v) { return "[" + Join(v, ", ") + "]"; }

// One exported link (and scene object): its geometry in its own frame, posed in the world.
struct Link {
  enum class Kind { kBox, kCylinder, kSphere, kMesh };
  std::string name;
  Kind kind = Kind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box
  double radius = 0.0, length = 0.0;               // cylinder (along the link z), sphere
  std::string stl, ply;                            // mesh: objects/<label>.stl and .ply (world frame)
  const core::TriangleMesh* mesh = nullptr;        // mesh: the object's
  core::Pose X_WL = core::Pose::Identity();
};

Link BoxLink(std::string name, const core::Box& b) {
  Link l;
  l.name = std::move(name);
  l.size = b.size;
  l.X_WL.linear() = b.rotation;
  l.X_WL.translation() = b.center;
  return l;
}

/// A cylinder's ends are flat when every sector of its height boundary (a supervised cylinder's,
/// world.json "height_boundary") ends within this of its extremes; otherwise its mesh, which follows
/// the boundary, is exported in place of the native cylinder (assumed: 1 mm).
constexpr double kFlatEndsM = 1e-3;
bool FlatEnds(const ModeledObject& o, const core::Cylinder& c) {
  for (const Eigen::Vector2d& h : o.height_boundary)
    if (!std::isnan(h[0]) && (std::abs(h[0] + 0.5 * c.height) > kFlatEndsM || std::abs(h[1] - 0.5 * c.height) > kFlatEndsM))
      return false;
  return true;
}

core::Result<std::vector<Link>> Links(const WorldModel& model) {
  std::vector<Link> links;
  for (std::size_t i = 0; i < model.support_planes.size(); ++i) {
    auto slab = PlaneSlab(model.support_planes[i].plane);
    if (slab.ok()) links.push_back(BoxLink("support_" + std::to_string(i), slab.value()));
  }
  for (const ModeledObject& o : model.objects) {
    const std::string name = o.type() + "_" + std::to_string(o.label);
    const std::string where = "object " + std::to_string(o.label) + " (" + o.type() + ")";
    Link l;
    l.name = name;
    if (const auto* b = std::get_if<core::Box>(&o.params)) {
      core::Box proper = *b;
      // Axes of either handedness describe the same box; URDF needs a rotation.
      if (proper.rotation.determinant() < 0) proper.rotation.col(2) *= -1.0;
      if (!core::IsRotation(proper.rotation)) return Status::Fail(where + ": params.rotation is not orthonormal");
      l = BoxLink(name, proper);
    } else if (const auto* c = std::get_if<core::Cylinder>(&o.params); c && FlatEnds(o, *c)) {
      Eigen::Vector3d axis = c->axis.normalized();
      if (!axis.allFinite()) return Status::Fail(where + ": params.axis is zero");
      if (axis.z() < 0) axis = -axis;  // a cylinder is symmetric; keeps the rotation from z small
      l.kind = Link::Kind::kCylinder;
      l.radius = c->radius;
      l.length = c->height;
      l.X_WL.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
      l.X_WL.translation() = c->center;
    } else if (const auto* s = std::get_if<core::Sphere>(&o.params)) {
      l.kind = Link::Kind::kSphere;
      l.radius = s->radius;
      l.X_WL.translation() = s->center;
    } else if (const auto* p = std::get_if<BoundedPlane>(&o.params)) {
      auto slab = PlaneSlab(*p);
      if (!slab.ok()) continue;
      l = BoxLink(name, slab.value());
    } else {
      if (o.mesh.empty()) continue;
      l.kind = Link::Kind::kMesh;
      l.stl = "objects/" + std::to_string(o.label) + ".stl";
      l.ply = "objects/" + std::to_string(o.label) + ".ply";
      l.mesh = &o.mesh;
    }
    links.push_back(std::move(l));
  }
  return links;
}

// URDF geometry; SDF's is the same shapes in elements instead of attributes.
std::string UrdfGeometry(const Link& l) {
  switch (l.kind) {
    case Link::Kind::kBox: return "<box size=\"" + Xyz(l.size) + "\"/>";
    case Link::Kind::kCylinder: return "<cylinder radius=\"" + Num(l.radius) + "\" length=\"" + Num(l.length) + "\"/>";
    case Link::Kind::kSphere: return "<sphere radius=\"" + Num(l.radius) + "\"/>";
    case Link::Kind::kMesh: return "<mesh filename=\"" + l.stl + "\"/>";
  }
  return "";
}
std::string SdfGeometry(const Link& l) {
  switch (l.kind) {
    case Link::Kind::kBox: return "<box><size>" + Xyz(l.size) + "</size></box>";
    case Link::Kind::kCylinder:
      return "<cylinder><radius>" + Num(l.radius) + "</radius><length>" + Num(l.length) + "</length></cylinder>";
    case Link::Kind::kSphere: return "<sphere><radius>" + Num(l.radius) + "</radius></sphere>";
    case Link::Kind::kMesh: return "<mesh><uri>" + l.stl + "</uri></mesh>";
  }
  return "";
}

std::string Urdf(const std::vector<Link>& links) {
  std::ostringstream u;
  u << "<?xml version=\"1.0\"?>\n<!-- scan2grasp world model: world frame, metres, radians -->\n"
    << "<robot name=\"world\">\n  <link name=\"base\"/>\n";
  for (const Link& l : links) {
    const std::string g = "<geometry>" + UrdfGeometry(l) + "</geometry>";
    u << "  <link name=\"" << l.name << "\">\n    <visual>" << g << "</visual>\n    <collision>" << g
      << "</collision>\n  </link>\n"
      << "  <joint name=\"" << l.name << "_joint\" type=\"fixed\">\n    <parent link=\"base\"/>\n    <child link=\""
      << l.name << "\"/>\n    <origin xyz=\"" << Xyz(l.X_WL.translation()) << "\" rpy=\""
      << Xyz(RpyFromRotation(l.X_WL.linear())) << "\"/>\n  </joint>\n";
  }
  u << "</robot>\n";
  return u.str();
}

std::string Sdf(const std::vector<Link>& links) {
  std::ostringstream s;
  // "world" is a reserved name in SDFormat (sdformat 12 refuses a world or model of that name).
  s << "<?xml version=\"1.0\"?>\n<!-- scan2grasp world model: world frame, metres, radians -->\n"
    << "<sdf version=\"1.7\">\n  <world name=\"scan2grasp\">\n    <model name=\"modeled_world\">\n"
    << "      <static>true</static>\n";
  for (const Link& l : links) {
    const std::string g = "<geometry>" + SdfGeometry(l) + "</geometry>";
    s << "      <link name=\"" << l.name << "\">\n        <pose>" << Xyz(l.X_WL.translation()) << " "
      << Xyz(RpyFromRotation(l.X_WL.linear())) << "</pose>\n        <visual name=\"visual\">" << g
      << "</visual>\n        <collision name=\"collision\">" << g << "</collision>\n      </link>\n";
  }
  s << "    </model>\n  </world>\n</sdf>\n";
  return s.str();
}

// scan2grasp scene objects are posed by the base of a cylinder (a link by its centre) and meshes
// keep the world frame of their file.
std::string SceneYaml(const std::vector<Link>& links, const std::string& name, const core::Pose& X_WS) {
  std::ostringstream y;
  y << "# scan2grasp scene of a modeled world (world.urdf's links as shapes): world frame, metres\n"
    << "name: " << nlohmann::json(name).dump() << "\nobjects:\n";
  constexpr double kDeg = 180.0 / M_PI;
  for (const Link& l : links) {
    Eigen::Vector3d position = l.X_WL.translation();
    y << "  - {name: " << l.name << ", ";
    switch (l.kind) {
      case Link::Kind::kBox: y << "shape: box, size: " << YamlVec(l.size); break;
      case Link::Kind::kCylinder:
        y << "shape: cylinder, radius: " << Num(l.radius) << ", height: " << Num(l.length);
        position -= l.X_WL.linear().col(2) * (l.length / 2);
        break;
      case Link::Kind::kSphere: y << "shape: sphere, radius: " << Num(l.radius); break;
      case Link::Kind::kMesh: y << "shape: mesh, file: " << l.ply; break;
    }
    y << ", pose: {position: " << YamlVec(position)
      << ", rpy_deg: " << YamlVec(RpyFromRotation(l.X_WL.linear()) * kDeg) << "}}\n";
  }
  if (!X_WS.isApprox(core::Pose::Identity())) {
    // The camera looks along its z axis (core::LookAt); 1 m ahead is as good a target as any.
    const Eigen::Vector3d eye = X_WS.translation();
    y << "sensor: {position: " << YamlVec(eye) << ", look_at: " << YamlVec(eye + X_WS.linear().col(2)) << "}\n";
  }
  return y.str();
}

// world.obj: the scene mesh, one group per link name (support planes and objects as in SceneMesh).
std::string Obj(const WorldModel& model) {
  std::ostringstream o;
  o << "# scan2grasp world model, metres, world frame\n";
  int base = 1;
  auto group = [&](const std::string& name, const core::TriangleMesh& m) {
    if (m.empty()) return;
    o << "o " << name << "\ng " << name << "\n";
    for (Eigen::Index i = 0; i < m.vertices.cols(); ++i) o << "v " << Xyz(m.vertices.col(i)) << "\n";
    for (Eigen::Index f = 0; f < m.faces.cols(); ++f)
      o << "f " << base + m.faces(0, f) << " " << base + m.faces(1, f) << " " << base + m.faces(2, f) << "\n";
    base += static_cast<int>(m.vertices.cols());
  };
  for (std::size_t i = 0; i < model.support_planes.size(); ++i)
    group("support_" + std::to_string(i), PlaneMesh(model.support_planes[i].plane));
  for (const ModeledObject& obj : model.objects) group(obj.type() + "_" + std::to_string(obj.label), obj.mesh);
  return o.str();
}

}  // namespace

core::Result<core::Box> PlaneSlab(const BoundedPlane& plane, double thickness_m) {
  const Eigen::Vector3d n = plane.plane.normal.normalized();
  const Eigen::Vector3d e1 = core::AnyOrthogonal(n), e2 = n.cross(e1);
  std::vector<Eigen::Vector2d> q;
  for (const Eigen::Vector3d& p : plane.boundary) q.emplace_back(e1.dot(p), e2.dot(p));
  const std::vector<Eigen::Vector2d> hull = internal::Hull2d(q);
  if (hull.size() < 3) return Status::Fail("bounded plane: its boundary spans no area");
  // The minimum-area enclosing rectangle has a side on a hull edge (Freeman and Shapira 1975).
  double best_area = std::numeric_limits<double>::infinity();
  Eigen::Vector2d best_u, best_lo, best_hi;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d u = (hull[(i + 1) % hull.size()] - hull[i]).normalized(), v(-u.y(), u.x());
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Eigen::Vector2d& h : hull) {
      const Eigen::Vector2d c(u.dot(h), v.dot(h));
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    const double area = (hi - lo).prod();
    if (area < best_area) {
      best_area = area;
      best_u = u;
      best_lo = lo;
      best_hi = hi;
    }
  }
  const Eigen::Vector3d u = e1 * best_u.x() + e2 * best_u.y(), v = n.cross(u);
  const Eigen::Vector2d mid = (best_lo + best_hi) / 2;
  core::Box b;
  b.rotation.col(0) = u;
  b.rotation.col(1) = v;
  b.rotation.col(2) = n;
  b.size = Eigen::Vector3d(best_hi.x() - best_lo.x(), best_hi.y() - best_lo.y(), thickness_m);
  // The rectangle's centre on the plane n.p + d = 0, the box centre half its thickness behind it.
  b.center = u * mid.x() + v * mid.y() - n * (plane.plane.d + thickness_m / 2);
  return b;
}

Status WriteWorldExports(const fs::path& dir, const WorldModel& model, const std::string& name, const core::Pose& X_WS) {
  auto links = Links(model);
  if (!links.ok()) return Status::Fail(dir.string() + ": " + links.status().message());
  for (const Link& l : links.value())
    if (l.kind == Link::Kind::kMesh)
      if (Status s = core::WriteMesh(dir / l.stl, *l.mesh); !s) return s;
  if (Status s = core::WriteTextFile(dir / "world.obj", Obj(model)); !s) return s;
  if (Status s = core::WriteMesh(dir / "world.stl", model.SceneMesh()); !s) return s;
  if (Status s = core::WriteTextFile(dir / "world.urdf", Urdf(links.value())); !s) return s;
  if (Status s = core::WriteTextFile(dir / "world.sdf", Sdf(links.value())); !s) return s;
  return core::WriteTextFile(dir / "scene.yaml", SceneYaml(links.value(), name, X_WS));
}

}  // namespace s2g::modeling
