#include "s2g/scenes/scene.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <set>
#include <sstream>

#include "s2g/core/io.h"
#include "s2g/core/mesh.h"
#include "s2g/core/rng.h"
#include "s2g/core/yaml_reader.h"
#include "s2g/scenes/generate.h"
#include "s2g/scenes/settle.h"
#include "s2g/scenes/structure.h"

#ifndef S2G_SCENE_LIBRARY
#error "S2G_SCENE_LIBRARY must name the built-in scene folder"
#endif

namespace s2g::scenes {
namespace fs = std::filesystem;
using core::Result;
using core::Status;

std::string ShapeName(Shape s) {
  switch (s) {
    case Shape::kBox: return "box";
    case Shape::kCylinder: return "cylinder";
    case Shape::kSphere: return "sphere";
    case Shape::kCone: return "cone";
    case Shape::kLathe: return "lathe";
    case Shape::kMesh: return "mesh";
    case Shape::kTerrain: return "terrain";
  }
  return "?";
}

namespace {

class Parser : public core::YamlReader {
 public:
  Parser(std::string source, fs::path base_dir) : core::YamlReader(std::move(source)), base_dir_(std::move(base_dir)) {}

  // A length: positive and at most kMaxSceneLengthM.
  double Length(const YAML::Node& node, const std::string& where) const {
    const double v = Positive(node, where);
    if (v > kMaxSceneLengthM) Fail(node, where, "must be at most " + Short(kMaxSceneLengthM) + " m, got " + node.Scalar());
    return v;
  }
  // n lengths.
  Eigen::VectorXd Lengths(const YAML::Node& node, const std::string& where, int n) const {
    const Eigen::VectorXd v = Vector(node, where, n);
    if (v.minCoeff() <= 0) Fail(node, where, "sizes must be positive");
    if (v.maxCoeff() > kMaxSceneLengthM) Fail(node, where, "sizes must be at most " + Short(kMaxSceneLengthM) + " m");
    return v;
  }
  // A point of n coordinates, each within kMaxSceneCoordinateM of the origin.
  Eigen::VectorXd Point(const YAML::Node& node, const std::string& where, int n) const {
    const Eigen::VectorXd v = Vector(node, where, n);
    if (v.cwiseAbs().maxCoeff() > kMaxSceneCoordinateM)
      Fail(node, where, "coordinates must lie within " + Short(kMaxSceneCoordinateM) + " m of the origin");
    return v;
  }
  double Coordinate(const YAML::Node& node, const std::string& where) const {
    const double v = Number(node, where);
    if (std::abs(v) > kMaxSceneCoordinateM) Fail(node, where, "must lie within " + Short(kMaxSceneCoordinateM) + " m of the origin");
    return v;
  }
  static std::string Short(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }

  Material ParseMaterial(const YAML::Node& node, const std::string& where) const {
    CheckKeys(node, where, {"reflectivity", "specular", "textureless"});
    Material m;
    auto unit = [&](const char* key, double& field) {
      if (!node[key]) return;
      field = Number(node[key], where + "." + key);
      if (field < 0 || field > 1) Fail(node[key], where + "." + key, "must lie in [0, 1], got " + node[key].Scalar());
    };
    unit("reflectivity", m.reflectivity);
    unit("specular", m.specular);
    if (node["textureless"]) {
      try {
        m.textureless = node["textureless"].as<bool>();
      } catch (const YAML::Exception&) {
        Fail(node["textureless"], where + ".textureless", "expected true or false");
      }
    }
    return m;
  }

  core::Pose Rpy(const Eigen::Vector3d& position, const Eigen::Vector3d& rpy_deg) const {
    core::Pose X = core::Pose::Identity();
    X.linear() = core::RotationFromRpy(rpy_deg * M_PI / 180.0);
    X.translation() = position;
    return X;
  }

  TubeSpec Tube(const YAML::Node& node, const std::string& where) const {
    if (!node.IsMap()) Fail(node, where, "expected a mapping {path, radius}");
    CheckKeys(node, where, {"path", "radius"});
    TubeSpec t;
    const YAML::Node p = Required(node, "path", where);
    if (!p.IsSequence() || p.size() < 2) Fail(p, where + ".path", "expected a list of at least 2 [x, z] or [x, y, z] points");
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::string at = where + ".path[" + std::to_string(i) + "]";
      const bool planar = p[i].IsSequence() && p[i].size() == 2;
      const Eigen::VectorXd v = Point(p[i], at, planar ? 2 : 3);
      t.path.push_back(planar ? Eigen::Vector3d(v[0], 0.0, v[1]) : Eigen::Vector3d(v));
      if (i > 0 && (t.path[i] - t.path[i - 1]).norm() < 1e-6)
        Fail(p[i], at, "coincides with the point before it");
    }
    const YAML::Node r = Required(node, "radius", where);
    if (r.IsSequence()) {
      if (r.size() != t.path.size())
        Fail(r, where + ".radius", "expected one radius, or one per path point (" + std::to_string(t.path.size()) + ")");
      for (std::size_t i = 0; i < r.size(); ++i) t.radius.push_back(Length(r[i], where + ".radius[" + std::to_string(i) + "]"));
    } else {
      t.radius.push_back(Length(r, where + ".radius"));
    }
    return t;
  }

  ObjectSpec Object(const YAML::Node& node, int index) const {
    const std::string where0 = "objects[" + std::to_string(index) + "]";
    if (!node.IsMap()) Fail(node, where0, "expected a mapping");
    ObjectSpec o;
    o.name = String(Required(node, "name", where0), where0 + ".name");
    const std::string where = where0 + " '" + o.name + "'";
    const std::string shape = String(Required(node, "shape", where), where + ".shape");
    std::set<std::string> keys = {"name", "shape", "position", "on", "yaw_deg", "pose", "mass", "material"};
    if (shape == "box") {
      o.shape = Shape::kBox;
      keys.insert("size");
      CheckKeys(node, where, keys);
      o.size = Lengths(Required(node, "size", where), where + ".size", 3);
    } else if (shape == "cylinder" || shape == "cone") {
      o.shape = shape == "cylinder" ? Shape::kCylinder : Shape::kCone;
      keys.insert({"radius", "height"});
      CheckKeys(node, where, keys);
      o.radius = Length(Required(node, "radius", where), where + ".radius");
      o.height = Length(Required(node, "height", where), where + ".height");
    } else if (shape == "sphere") {
      o.shape = Shape::kSphere;
      keys.insert("radius");
      CheckKeys(node, where, keys);
      o.radius = Length(Required(node, "radius", where), where + ".radius");
    } else if (shape == "lathe") {
      o.shape = Shape::kLathe;
      keys.insert({"profile", "thickness", "tubes"});
      CheckKeys(node, where, keys);
      const YAML::Node p = Required(node, "profile", where);
      if (!p.IsSequence() || p.size() < 2) Fail(p, where + ".profile", "expected a list of at least 2 [radius, height] pairs");
      for (std::size_t i = 0; i < p.size(); ++i) {
        const Eigen::Vector2d rh = Point(p[i], where + ".profile[" + std::to_string(i) + "]", 2);
        if (rh.x() < 0) Fail(p[i], where + ".profile[" + std::to_string(i) + "]", "radius must not be negative");
        o.profile.push_back(rh);
      }
      if (node["thickness"]) o.thickness = Length(node["thickness"], where + ".thickness");
      if (const YAML::Node t = node["tubes"]) {
        if (!t.IsSequence()) Fail(t, where + ".tubes", "expected a list of {path, radius}");
        for (std::size_t i = 0; i < t.size(); ++i) o.tubes.push_back(Tube(t[i], where + ".tubes[" + std::to_string(i) + "]"));
      }
    } else if (shape == "mesh") {
      o.shape = Shape::kMesh;
      keys.insert("file");
      CheckKeys(node, where, keys);
      const fs::path f = String(Required(node, "file", where), where + ".file");
      o.file = f.is_absolute() ? f : base_dir_ / f;
      if (!fs::exists(o.file)) Fail(node["file"], where + ".file", "mesh file '" + o.file.string() + "' does not exist");
    } else if (shape == "terrain") {
      o.shape = Shape::kTerrain;
      keys.insert({"size", "amplitude", "grain", "seed"});
      CheckKeys(node, where, keys);
      const Eigen::Vector2d xy = Lengths(Required(node, "size", where), where + ".size", 2);
      o.size << xy, 0.0;
      o.amplitude = Length(Required(node, "amplitude", where), where + ".amplitude");
      o.grain = Length(Required(node, "grain", where), where + ".grain");
      const double points = 1.0 * TerrainGridPoints(xy.x(), o.grain) * TerrainGridPoints(xy.y(), o.grain);
      if (points > kMaxTerrainPoints)
        Fail(node["grain"], where + ".grain", "too fine for the size: " + std::to_string(static_cast<long long>(points)) +
                                                 " grid points, at most " +
                                                 std::to_string(static_cast<long long>(kMaxTerrainPoints)));
      const YAML::Node seed = Required(node, "seed", where);
      const double sd = Number(seed, where + ".seed");
      if (sd < 0 || sd != std::floor(sd) || sd > 9007199254740992.0)  // 2^53: exact in a double
        Fail(seed, where + ".seed", "expected a whole number >= 0, got " + seed.Scalar());
      o.seed = static_cast<std::uint64_t>(sd);
    } else {
      Fail(node["shape"], where + ".shape",
           "unknown shape '" + shape + "' (expected box, cylinder, sphere, cone, lathe, mesh or terrain)");
    }
    if (node["mass"]) o.mass_kg = Positive(node["mass"], where + ".mass");
    if (node["material"]) o.material = ParseMaterial(node["material"], where + ".material");
    if (node["position"] && node["pose"]) Fail(node, where, "give either 'position' (standing on the support) or 'pose', not both");
    if (node["on"] && !node["position"]) Fail(node["on"], where + ".on", "'on' names the shelf that 'position: [x, y]' stands the object on");
    if (node["pose"]) {
      const YAML::Node pose = node["pose"];
      CheckKeys(pose, where + ".pose", {"position", "rpy_deg"});
      if (node["yaw_deg"]) Fail(node["yaw_deg"], where + ".yaw_deg", "with 'pose', give the rotation as pose.rpy_deg");
      const Eigen::Vector3d pos = Point(Required(pose, "position", where + ".pose"), where + ".pose.position", 3);
      const Eigen::Vector3d rpy = pose["rpy_deg"] ? Eigen::Vector3d(Vector(pose["rpy_deg"], where + ".pose.rpy_deg", 3))
                                                  : Eigen::Vector3d::Zero();
      o.on_support = false;
      o.X_WO = Rpy(pos, rpy);
    } else {
      o.on_support = true;
      o.position_xy = Point(Required(node, "position", where), where + ".position", 2);
      if (node["on"]) {
        const double on = Number(node["on"], where + ".on");
        if (on < 0 || on != std::floor(on)) Fail(node["on"], where + ".on", "expected a shelf number: 0 (the support), 1, 2, ...");
        o.on = static_cast<int>(on);
      }
      if (node["yaw_deg"]) o.yaw_deg = Number(node["yaw_deg"], where + ".yaw_deg");
    }
    return o;
  }

  // A support board: `support:` (with its material) or one of `shelves:` (without).
  SupportSpec Board(const YAML::Node& s, const std::string& where, bool with_material) const {
    if (with_material) CheckKeys(s, where, {"size", "height", "position", "material"});
    else CheckKeys(s, where, {"size", "height", "position"});
    SupportSpec sup;
    sup.size = Lengths(Required(s, "size", where), where + ".size", 3);
    sup.height = Coordinate(Required(s, "height", where), where + ".height");
    if (s["position"]) sup.position_xy = Point(s["position"], where + ".position", 2);
    if (s["material"]) sup.material = ParseMaterial(s["material"], where + ".material");
    return sup;
  }

  SceneSpec Scene(const YAML::Node& root) const {
    CheckKeys(root, "scene", {"name", "support", "shelves", "objects", "sensor"});
    SceneSpec spec;
    spec.source = source();
    spec.name = String(Required(root, "name", "scene"), "name");
    if (root["support"]) spec.support = Board(root["support"], "support", true);
    if (const YAML::Node sh = root["shelves"]) {
      if (!sh.IsSequence()) Fail(sh, "shelves", "expected a list of {size, height, position}");
      if (!spec.support) Fail(sh, "shelves", "shelves need a support (their material is the support's)");
      for (std::size_t i = 0; i < sh.size(); ++i) spec.shelves.push_back(Board(sh[i], "shelves[" + std::to_string(i) + "]", false));
    }
    const YAML::Node objs = Required(root, "objects", "scene");
    if (!objs.IsSequence()) Fail(objs, "objects", "expected a list of objects");
    std::set<std::string> names;
    for (std::size_t i = 0; i < objs.size(); ++i) {
      ObjectSpec o = Object(objs[i], static_cast<int>(i));
      if (!names.insert(o.name).second) Fail(objs[i], "objects[" + std::to_string(i) + "]", "duplicate object name '" + o.name + "'");
      if (o.on_support && !spec.support)
        Fail(objs[i], "objects[" + std::to_string(i) + "] '" + o.name + "'",
             "'position: [x, y]' stands an object on the support, but the scene has no support; use 'pose'");
      if (o.on > static_cast<int>(spec.shelves.size()))
        Fail(objs[i]["on"], "objects[" + std::to_string(i) + "] '" + o.name + "'.on",
             "shelf " + std::to_string(o.on) + " does not exist (the scene has " + std::to_string(spec.shelves.size()) +
                 "; 0 is the support)");
      spec.objects.push_back(std::move(o));
    }
    if (root["sensor"]) {
      const YAML::Node s = root["sensor"];
      if (!s.IsMap()) Fail(s, "sensor", "expected a mapping of keys");
      if (s["model"]) spec.sensor.model = String(s["model"], "sensor.model");
      if (s["position"]) spec.sensor.position = Point(s["position"], "sensor.position", 3);
      if (s["look_at"]) spec.sensor.look_at = Point(s["look_at"], "sensor.look_at", 3);
      if ((spec.sensor.position - spec.sensor.look_at).norm() < 1e-6)
        Fail(s, "sensor", "position and look_at coincide");
      if (s["views"]) {
        const YAML::Node vs = s["views"];
        if (!vs.IsSequence() || vs.size() == 0) Fail(vs, "sensor.views", "expected a list of {position, look_at}");
        for (std::size_t i = 0; i < vs.size(); ++i) {
          const std::string w = "sensor.views[" + std::to_string(i) + "]";
          CheckKeys(vs[i], w, {"position", "look_at"});
          SensorView v;
          v.position = Point(Required(vs[i], "position", w), w + ".position", 3);
          v.look_at = Point(Required(vs[i], "look_at", w), w + ".look_at", 3);
          if ((v.position - v.look_at).norm() < 1e-6) Fail(vs[i], w, "position and look_at coincide");
          spec.sensor.views.push_back(v);
        }
      }
      // Every other key is a parameter of the sensor preset, checked by sim against the sensor's kind.
      std::set<std::string> seen;
      for (const auto& kv : s) {
        const std::string key = kv.first.as<std::string>();
        if (!seen.insert(key).second) Fail(kv.first, "sensor", "key '" + key + "' given twice");
        if (key == "model" || key == "position" || key == "look_at" || key == "views") continue;
        if (!kv.second.IsScalar()) Fail(kv.second, "sensor." + key, "expected a single value");
        spec.sensor.params.push_back({key, kv.second.Scalar(), Line(kv.first)});
      }
    }
    return spec;
  }

 private:
  fs::path base_dir_;
};

}  // namespace

Result<SceneSpec> ParseSceneSpec(const std::string& text, const std::string& source, const fs::path& base_dir) {
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root || root.IsNull()) return Status::Fail(source + ": empty scene file");
    return Parser(source, base_dir).Scene(root);
  } catch (const core::YamlError& e) {
    return Status::Fail(e.message);
  } catch (const YAML::Exception& e) {
    return Status::Fail(source + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

fs::path BuiltinSceneDir() { return fs::path(S2G_SCENE_LIBRARY); }

std::vector<std::string> BuiltinSceneNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(BuiltinSceneDir(), ec); it != fs::recursive_directory_iterator();
       ++it) {
    if (it->path().extension() == ".yaml") {
      fs::path rel = fs::relative(it->path(), BuiltinSceneDir());
      names.push_back(rel.replace_extension().generic_string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

Result<SceneSpec> LoadSceneSpec(const std::string& name_or_path) {
  fs::path path = name_or_path;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    if (IsGeneratedSceneName(name_or_path)) return GeneratedSceneSpec(name_or_path);
    const fs::path builtin = BuiltinSceneDir() / (name_or_path + ".yaml");
    if (fs::exists(builtin, ec)) {
      path = builtin;
    } else {
      std::string list;
      for (const auto& n : BuiltinSceneNames()) list += " " + n;
      return Status::Fail(name_or_path + ": no such scene file, and not a built-in scene (built-in:" + list +
                          "; generated: " + kGeneratedTabletopPrefix + "<seed>, " + kSettledTabletopPrefix +
                          "<seed>[-n<objects>])");
    }
  }
  auto text = core::ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseSceneSpec(text.value(), path.string(), path.parent_path());
}

// ---------------------------------------------------------------------------------------- compile
core::TriangleMesh Scene::SupportMesh() const {
  core::TriangleMesh mesh = support ? core::MakeBoxMesh(*support) : core::TriangleMesh{};
  for (const core::Box& shelf : shelves) mesh.Append(core::MakeBoxMesh(shelf));
  return mesh;
}

namespace {
// Part of each face from its normal in the object frame (SceneObject::face_part).
std::vector<std::uint32_t> FaceParts(const core::TriangleMesh& mesh_O, Shape shape) {
  std::vector<std::uint32_t> part(mesh_O.num_faces(), 0);
  if (shape != Shape::kBox && shape != Shape::kCylinder && shape != Shape::kCone) return part;
  constexpr double kCapCos = 0.999;  // a face whose normal is within 2.6 deg of the axis is a cap
  for (Eigen::Index f = 0; f < mesh_O.faces.cols(); ++f) {
    const Eigen::Vector3d a = mesh_O.vertices.col(mesh_O.faces(0, f)), b = mesh_O.vertices.col(mesh_O.faces(1, f)),
                          c = mesh_O.vertices.col(mesh_O.faces(2, f));
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    auto& p = part[static_cast<std::size_t>(f)];
    if (shape == Shape::kBox) {
      int axis = 0;
      n.cwiseAbs().maxCoeff(&axis);
      p = static_cast<std::uint32_t>(2 * axis + (n[axis] > 0 ? 1 : 0));
    } else if (n.z() < -kCapCos) {
      p = 1;  // bottom (cylinder) or base (cone)
    } else if (shape == Shape::kCylinder && n.z() > kCapCos) {
      p = 2;  // top
    }
  }
  return part;
}
}  // namespace

std::vector<std::uint32_t> Scene::SupportFaceParts() const {
  if (!support) return {};
  core::Box b = *support;
  b.center.setZero();
  b.rotation.setIdentity();
  std::vector<std::uint32_t> parts = FaceParts(core::MakeBoxMesh(b), Shape::kBox);
  const std::size_t per_board = parts.size();
  for (std::size_t k = 0; k < shelves.size(); ++k) parts.insert(parts.end(), parts.begin(), parts.begin() + static_cast<std::ptrdiff_t>(per_board));
  return parts;
}

const SceneObject* Scene::FindObject(std::uint32_t label) const {
  for (const auto& o : objects)
    if (o.label == label) return &o;
  return nullptr;
}

namespace {
// Segments around a lathe's tubes (its body has 96).
constexpr int kTubeSegments = 24;

// "1 edge borders", "2 edges border", for messages.
std::string Edges(std::size_t n) { return std::to_string(n) + (n == 1 ? " edge borders" : " edges border"); }

// "(x, y, z)", for messages.
std::string Point3(const Eigen::Vector3d& p) {
  std::ostringstream o;
  o << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return o.str();
}

// The object's mesh and primitive in its own frame.
Result<std::pair<core::TriangleMesh, Primitive>> ObjectGeometry(const ObjectSpec& o) {
  switch (o.shape) {
    case Shape::kBox: {
      core::Box b;
      b.size = o.size;
      return std::make_pair(core::MakeBoxMesh(b), Primitive(b));
    }
    case Shape::kCylinder: {
      core::Cylinder c;
      c.center = Eigen::Vector3d(0, 0, o.height / 2);
      c.radius = o.radius;
      c.height = o.height;
      return std::make_pair(core::MakeCylinderMesh(c, 96), Primitive(c));
    }
    case Shape::kSphere: {
      core::Sphere s;
      s.radius = o.radius;
      return std::make_pair(core::MakeSphereMesh(s, 64, 32), Primitive(s));
    }
    case Shape::kCone: {
      core::Rotational r;
      r.profile = {{o.radius, 0.0}, {0.0, o.height}};
      return std::make_pair(core::MakeRotationalMesh(r, 0.0, 96), Primitive(r));
    }
    case Shape::kLathe: {
      core::Rotational r;
      r.profile = o.profile;
      core::TriangleMesh mesh = core::MakeRotationalMesh(r, o.thickness, 96);
      for (const TubeSpec& t : o.tubes) mesh.Append(core::MakeTubeMesh(t.path, t.radius, kTubeSegments));
      return std::make_pair(std::move(mesh), Primitive(r));
    }
    case Shape::kTerrain: return std::make_pair(TerrainMesh(TerrainHeights(o)), Primitive());
    case Shape::kMesh: {
      auto m = core::ReadMesh(o.file);
      if (!m.ok()) return m.status();
      const double area = m.value().SurfaceArea();
      if (!(area > 0.0) || !std::isfinite(area))
        return Status::Fail("mesh file '" + o.file.string() + "' has no surface: its " + std::to_string(m.value().num_faces()) +
                            " faces have zero area");
      if (const double span = m.value().Bounds().sizes().maxCoeff(); span > kMaxSceneLengthM)
        return Status::Fail("mesh file '" + o.file.string() + "' spans " + std::to_string(span) + " m, more than " +
                            std::to_string(static_cast<int>(kMaxSceneLengthM)) + " m (units other than metres?)");
      if (const core::SurfaceTopology t = core::CheckSurfaceTopology(m.value()); !t.closed())
        return Status::Fail("mesh file '" + o.file.string() + "' " +
                            (t.open_edges ? "is open: " + Edges(t.open_edges) + " one face only"
                                          : "is not manifold: " + Edges(t.nonmanifold_edges) + " three faces or more") +
                            " (one from " + Point3(t.example_a) + " to " + Point3(t.example_b) +
                            "); an object must be the closed surface of a solid");
      return std::make_pair(std::move(m).value(), Primitive());
    }
  }
  return Status::Fail("unknown shape");
}

Primitive TransformPrimitive(const Primitive& p, const core::Pose& X) {
  return std::visit(
      [&](const auto& v) -> Primitive {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, core::Box>) {
          core::Box b = v;
          b.center = X * v.center;
          b.rotation = X.linear() * v.rotation;
          return b;
        } else if constexpr (std::is_same_v<T, core::Cylinder>) {
          core::Cylinder c = v;
          c.center = X * v.center;
          c.axis = X.linear() * v.axis;
          return c;
        } else if constexpr (std::is_same_v<T, core::Sphere>) {
          core::Sphere s = v;
          s.center = X * v.center;
          return s;
        } else if constexpr (std::is_same_v<T, core::Rotational>) {
          core::Rotational r = v;
          r.base = X * v.base;
          r.axis = X.linear() * v.axis;
          return r;
        } else {
          return v;
        }
      },
      p);
}
}  // namespace

namespace {
// Objects may touch (share a face, rest on each other) but not share volume: two closed objects
// whose surfaces reach more than this into each other are refused. Assumed: the settled tabletops
// keep Bullet's contacts within 0.5 mm (settle.h), so twice that is a mistake, not a contact.
constexpr double kMaxInterpenetrationM = 0.001;
// Surface samples per object in that test (besides its vertices): on a 10 cm box, one per 2.4 mm
// on average, so an overlap a few millimetres wide is found.
constexpr std::size_t kInterpenetrationSamples = 4000;

// How far the deepest vertex or surface sample of `a` lies inside the closed mesh of `b` (0 when none
// does). Seeded, so the same scene always gives the same answer.
double DeepestInside(const core::TriangleMesh& a, const core::AabbTree& b) {
  const Eigen::AlignedBox3d box = b.mesh().Bounds();
  double depth = 0.0;
  const auto visit = [&](const Eigen::Vector3d& p) {
    if (box.contains(p) && b.Contains(p)) depth = std::max(depth, b.ClosestPoint(p).distance);
  };
  for (Eigen::Index v = 0; v < a.vertices.cols(); ++v) visit(a.vertices.col(v));
  core::Rng rng(0);
  const Eigen::Matrix3Xd samples = core::SampleSurface(a, kInterpenetrationSamples, rng);
  for (Eigen::Index k = 0; k < samples.cols(); ++k) visit(samples.col(k));
  return depth;
}

// Fails, naming both objects and their overlap, when two closed objects interpenetrate. Open meshes
// (no inside) and slabs (structure.h: terrains, walls, floors, boards) are left out: boards are sunk
// into terrains on purpose (industrial/vermiculite_pit), and a modelled object reaching a few
// millimetres into its modelled support must still export as a scene (modeling/export.h).
Status CheckObjectsApart(const Scene& scene) {
  const std::size_t n = scene.objects.size();
  std::vector<std::unique_ptr<core::AabbTree>> tree(n);
  std::vector<char> solid(n);
  std::vector<Eigen::AlignedBox3d> bounds(n);
  for (std::size_t i = 0; i < n; ++i) {
    solid[i] = !IsSlab(scene.objects[i]) && core::CheckSurfaceTopology(scene.objects[i].mesh).closed();  // STL files too
    if (solid[i]) bounds[i] = scene.objects[i].mesh.Bounds();
  }
  const auto tree_of = [&](std::size_t i) -> const core::AabbTree& {
    if (!tree[i]) tree[i] = std::make_unique<core::AabbTree>(scene.objects[i].mesh);
    return *tree[i];
  };
  for (std::size_t i = 0; i < n; ++i) {
    const SceneObject& a = scene.objects[i];
    if (!solid[i]) continue;
    for (std::size_t j = i + 1; j < n; ++j) {
      const SceneObject& b = scene.objects[j];
      if (!solid[j] || !bounds[i].intersects(bounds[j])) continue;
      const double depth = std::max(DeepestInside(a.mesh, tree_of(j)), DeepestInside(b.mesh, tree_of(i)));
      if (depth > kMaxInterpenetrationM) {
        std::ostringstream m;
        m << scene.source << ": objects '" << a.name << "' and '" << b.name << "' interpenetrate by " << std::fixed
          << std::setprecision(1) << depth * 1000 << std::defaultfloat << " mm (objects may touch, but not overlap by more than "
          << kMaxInterpenetrationM * 1000 << " mm)";
        return Status::Fail(m.str());
      }
    }
  }
  return Status::Ok();
}
}  // namespace

Result<Scene> CompileScene(const SceneSpec& spec) {
  Scene scene;
  scene.name = spec.name;
  scene.source = spec.source;
  scene.sensor = spec.sensor;
  auto board = [](const SupportSpec& b) {
    core::Box top;
    top.size = b.size;
    top.center = Eigen::Vector3d(b.position_xy.x(), b.position_xy.y(), b.height - b.size.z() / 2);
    return top;
  };
  if (spec.support) {
    scene.support = board(*spec.support);
    scene.support_plane = core::Plane{Eigen::Vector3d::UnitZ(), -spec.support->height};
    scene.support_material = spec.support->material;
  }
  for (const SupportSpec& s : spec.shelves) scene.shelves.push_back(board(s));
  std::uint32_t label = core::kFirstObjectLabel;
  for (const auto& o : spec.objects) {
    auto geom = ObjectGeometry(o);
    if (!geom.ok()) return Status::Fail(spec.source + ": object '" + o.name + "': " + geom.status().message());
    auto [mesh, primitive] = std::move(geom).value();
    core::Pose X = o.X_WO;
    double base_z = mesh.Transformed(X).Bounds().min().z();
    if (o.on_support) {
      X = core::Pose::Identity();
      X.linear() = Eigen::AngleAxisd(o.yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const double min_z = mesh.Transformed(X).Bounds().min().z();
      base_z = o.on == 0 ? spec.support->height : spec.shelves[static_cast<std::size_t>(o.on - 1)].height;
      X.translation() = Eigen::Vector3d(o.position_xy.x(), o.position_xy.y(), base_z - min_z);
    }
    SceneObject so;
    so.name = o.name;
    so.label = label++;
    so.shape = o.shape;
    so.mesh = mesh.Transformed(X);
    so.primitive = TransformPrimitive(primitive, X);
    so.thickness = o.thickness;
    so.X_WO = X;
    so.stands_on = core::Plane{Eigen::Vector3d::UnitZ(), -base_z};
    so.mass_kg = o.mass_kg ? *o.mass_kg : std::abs(mesh.Volume()) * kDefaultDensityKgM3;
    so.material = o.material;
    so.face_part = FaceParts(mesh, o.shape);
    if (o.shape == Shape::kTerrain) so.terrain = TerrainHeights(o);
    // A lathe's tubes follow its body in the mesh (2 x kTubeSegments faces per path point): parts 1, 2, ...
    auto end = so.face_part.end();
    for (std::size_t k = o.tubes.size(); k-- > 0;) {
      const auto faces = static_cast<std::ptrdiff_t>(2 * kTubeSegments * o.tubes[k].path.size());
      std::fill(end - faces, end, static_cast<std::uint32_t>(k + 1));
      end -= faces;
    }
    scene.objects.push_back(std::move(so));
  }
  if (Status s = CheckObjectsApart(scene); !s) return s;
  return scene;
}

}  // namespace s2g::scenes
