// SceneSpecToYaml: a scene spec written as the scene file ParseSceneSpec reads (scene.h).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "s2g/scenes/scene.h"

namespace s2g::scenes {
namespace {

// The shortest of 15-17 significant digits that reads back to the same double.
std::string Num(double v) {
  if (v == 0.0) return "0";  // no "-0"
  char b[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  return b;
}

template <class V>
std::string Vec(const V& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}

// A double-quoted YAML string.
std::string Quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string MaterialYaml(const Material& m) {
  const Material d;
  if (m.reflectivity == d.reflectivity && m.specular == d.specular &&
      m.textureless == d.textureless)
    return "";
  return ", material: {reflectivity: " + Num(m.reflectivity) + ", specular: " + Num(m.specular) +
         ", textureless: " + (m.textureless ? "true" : "false") + "}";
}

std::string BoardYaml(const SupportSpec& b) {
  return "{size: " + Vec(b.size) + ", height: " + Num(b.height) +
         ", position: " + Vec(b.position_xy);
}

std::string ShapeYaml(const ObjectSpec& o) {
  std::string s = "shape: " + ShapeName(o.shape);
  switch (o.shape) {
    case Shape::kBox:
      return s + ", size: " + Vec(o.size);
    case Shape::kCylinder:
    case Shape::kCone:
      return s + ", radius: " + Num(o.radius) + ", height: " + Num(o.height);
    case Shape::kSphere:
      return s + ", radius: " + Num(o.radius);
    case Shape::kMesh:
      return s + ", file: " + Quote(o.file.string());
    case Shape::kTerrain:
      return s + ", size: " + Vec(o.size.head<2>()) + ", amplitude: " + Num(o.amplitude) +
             ", grain: " + Num(o.grain) + ", seed: " + std::to_string(o.seed);
    case Shape::kLathe: {
      s += ", profile: [";
      for (std::size_t i = 0; i < o.profile.size(); ++i) s += (i ? ", " : "") + Vec(o.profile[i]);
      s += "]";
      if (o.thickness > 0) s += ", thickness: " + Num(o.thickness);
      if (o.tubes.empty()) return s;
      s += ", tubes: [";
      for (std::size_t t = 0; t < o.tubes.size(); ++t) {
        s += std::string(t ? ", " : "") + "{path: [";
        for (std::size_t i = 0; i < o.tubes[t].path.size(); ++i)
          s += (i ? ", " : "") + Vec(o.tubes[t].path[i]);
        s += "], radius: ";
        if (o.tubes[t].radius.size() == 1) {
          s += Num(o.tubes[t].radius[0]);
        } else {
          s += "[";
          for (std::size_t i = 0; i < o.tubes[t].radius.size(); ++i)
            s += (i ? ", " : "") + Num(o.tubes[t].radius[i]);
          s += "]";
        }
        s += "}";
      }
      return s + "]";
    }
  }
  return s;
}

// Free poses' angles are rounded to 1 / kRpyStepsPerDeg degrees: a rotation's angles come back from
// its matrix a few 1e-15 degrees off, which would otherwise show ("89.99999999999999") and change
// in every round trip. 1e-9 degrees moves a point 0.2 m away by 3.5e-12 m.
constexpr double kRpyStepsPerDeg =
    1e9;  // exact in a double, so k / 1e9 is the double nearest k 1e-9

std::string PlacementYaml(const ObjectSpec& o) {
  if (!o.on_support) {
    Eigen::Vector3d rpy = core::RpyFromRotation(o.X_WO.linear()) * (180.0 / M_PI);
    for (int i = 0; i < 3; ++i) rpy[i] = std::round(rpy[i] * kRpyStepsPerDeg) / kRpyStepsPerDeg;
    return "pose: {position: " + Vec(o.X_WO.translation()) + ", rpy_deg: " + Vec(rpy) + "}";
  }
  std::string s = "position: " + Vec(o.position_xy);
  if (o.yaw_deg != 0) s += ", yaw_deg: " + Num(o.yaw_deg);
  if (o.on != 0) s += ", on: " + std::to_string(o.on);
  return s;
}

}  // namespace

std::string SceneSpecToYaml(const SceneSpec& spec) {
  std::ostringstream y;
  y << "# scan2grasp scene (" << spec.source << "): world frame, metres\n";
  y << "name: " << Quote(spec.name) << "\n";
  if (spec.support)
    y << "support: " << BoardYaml(*spec.support) << MaterialYaml(spec.support->material) << "}\n";
  if (!spec.shelves.empty()) {
    y << "shelves:\n";
    for (const SupportSpec& s : spec.shelves) y << "  - " << BoardYaml(s) << "}\n";
  }
  y << (spec.objects.empty() ? "objects: []\n" : "objects:\n");
  for (const ObjectSpec& o : spec.objects) {
    y << "  - {name: " << Quote(o.name) << ", " << ShapeYaml(o) << ", " << PlacementYaml(o);
    if (o.mass_kg) y << ", mass: " << Num(*o.mass_kg);
    y << MaterialYaml(o.material) << "}\n";
  }
  const SensorSpec& s = spec.sensor;
  y << "sensor:\n  model: " << Quote(s.model) << "\n  position: " << Vec(s.position)
    << "\n  look_at: " << Vec(s.look_at) << "\n";
  if (!s.views.empty()) {
    y << "  views:\n";
    for (const SensorView& v : s.views)
      y << "    - {position: " << Vec(v.position) << ", look_at: " << Vec(v.look_at) << "}\n";
  }
  for (const SensorParam& p : s.params) y << "  " << p.key << ": " << Quote(p.value) << "\n";
  return y.str();
}

}  // namespace s2g::scenes
