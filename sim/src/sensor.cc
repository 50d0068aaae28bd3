#include "s2g/sim/sensor.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include "s2g/core/io.h"
#include "s2g/core/yaml_reader.h"

#ifndef S2G_SENSOR_LIBRARY
#error "S2G_SENSOR_LIBRARY must name the sensor preset folder"
#endif

namespace s2g::sim {
namespace fs = std::filesystem;
using core::Result;
using core::Status;

// ------------------------------------------------------------------------------------------ params
void Params::Add(const std::string& key, double& field, const std::string& doc) {
  entries_.push_back({key, Type::kNumber, &field, doc});
}
void Params::Add(const std::string& key, int& field, const std::string& doc) {
  entries_.push_back({key, Type::kInteger, &field, doc});
}
void Params::Add(const std::string& key, bool& field, const std::string& doc) {
  entries_.push_back({key, Type::kBool, &field, doc});
}
void Params::Add(const std::string& key, std::string& field, const std::string& doc) {
  entries_.push_back({key, Type::kString, &field, doc});
}

void Params::AddNoise(const std::string& key, double& field, const std::string& doc) {
  entries_.push_back({key, Type::kNumber, &field, doc, true});
}

core::Status Params::ScaleNoise(double factor) {
  if (!(factor >= 0) || !std::isfinite(factor))
    return core::Status::Fail("noise multiplier must be finite and not negative, got " + std::to_string(factor));
  for (const Entry& e : entries_)
    if (e.noise) *static_cast<double*>(e.field) *= factor;
  return core::Status::Ok();
}

std::string Params::Keys() const {
  std::string list;
  for (const auto& e : entries_) list += (list.empty() ? "" : ", ") + e.key;
  return list;
}

namespace {
std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}
}  // namespace

Status Params::Set(const std::string& key, const std::string& value, const std::string& where) {
  const auto it = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; });
  if (it == entries_.end()) {
    std::vector<std::string> keys;
    for (const auto& e : entries_) keys.push_back(e.key);
    return Status::Fail(where + ": unknown sensor parameter '" + key + "' (did you mean '" + core::NearestKey(key, keys) +
                        "'? valid: " + Keys() + ")");
  }
  const std::string what = where + ": sensor parameter '" + key + "'";
  switch (it->type) {
    case Type::kNumber: {
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !std::isfinite(v))
        return Status::Fail(what + ": expected a finite number, got '" + value + "'");
      *static_cast<double*>(it->field) = v;
      return Status::Ok();
    }
    case Type::kInteger: {
      char* end = nullptr;
      const long v = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || v < -1000000000L || v > 1000000000L)
        return Status::Fail(what + ": expected an integer, got '" + value + "'");
      *static_cast<int*>(it->field) = static_cast<int>(v);
      return Status::Ok();
    }
    case Type::kBool: {
      bool* b = static_cast<bool*>(it->field);
      if (value == "true" || value == "yes" || value == "on" || value == "1") *b = true;
      else if (value == "false" || value == "no" || value == "off" || value == "0") *b = false;
      else return Status::Fail(what + ": expected true or false, got '" + value + "'");
      return Status::Ok();
    }
    case Type::kString: *static_cast<std::string*>(it->field) = value; return Status::Ok();
  }
  return Status::Fail(what + ": unsupported type");
}

std::string Params::ValueText(const Entry& e) {
  switch (e.type) {
    case Type::kNumber: {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.17g", *static_cast<const double*>(e.field));
      return buf;
    }
    case Type::kInteger: return std::to_string(*static_cast<const int*>(e.field));
    case Type::kBool: return *static_cast<const bool*>(e.field) ? "true" : "false";
    case Type::kString: return *static_cast<const std::string*>(e.field);
  }
  return "";
}

SensorInfo Sensor::Info() const {
  SensorInfo info{name_, kind_, preset_, {}};
  for (const auto& e : params_.entries()) info.params.push_back({e.key, e.type, Params::ValueText(e)});
  return info;
}

// ----------------------------------------------------------------------------------------- presets
fs::path SensorPresetDir() { return fs::path(S2G_SENSOR_LIBRARY); }

namespace {
struct Preset {
  std::string name, kind, summary;
  fs::path file;
  std::vector<scenes::SensorParam> params;
};

Result<Preset> LoadPreset(const fs::path& file) {
  auto text = core::ReadTextFile(file);
  if (!text.ok()) return text.status();
  Preset p;
  p.file = file;
  try {
    const YAML::Node root = YAML::Load(text.value());
    if (!root.IsMap()) return Status::Fail(file.string() + ": expected a mapping of sensor parameters");
    auto line = [&](const YAML::Node& n) { return file.string() + ":" + std::to_string(n.Mark().line + 1); };
    std::set<std::string> seen;
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (!seen.insert(key).second) return Status::Fail(line(kv.first) + ": key '" + key + "' given twice");
      if (!kv.second.IsScalar()) return Status::Fail(line(kv.second) + ": " + key + ": expected a single value");
      if (key == "name") p.name = kv.second.Scalar();
      else if (key == "kind") p.kind = kv.second.Scalar();
      else if (key == "summary") p.summary = kv.second.Scalar();
      else p.params.push_back({key, kv.second.Scalar(), line(kv.first)});
    }
  } catch (const YAML::Exception& e) {
    return Status::Fail(file.string() + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (p.name.empty()) return Status::Fail(file.string() + ": missing required key 'name'");
  if (p.kind.empty()) return Status::Fail(file.string() + ": missing required key 'kind'");
  return p;
}
}  // namespace

std::vector<PresetInfo> SensorPresets() {
  std::vector<PresetInfo> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(SensorPresetDir(), ec)) {
    if (entry.path().extension() != ".yaml") continue;
    auto p = LoadPreset(entry.path());
    if (p.ok()) out.push_back({p.value().name, p.value().kind, p.value().summary, entry.path()});
  }
  std::sort(out.begin(), out.end(), [](const PresetInfo& a, const PresetInfo& b) { return a.name < b.name; });
  return out;
}

std::vector<std::string> SensorNames() {
  std::vector<std::string> names;
  for (const auto& p : SensorPresets()) names.push_back(p.name);
  return names;
}

Result<std::unique_ptr<Sensor>> MakeSensor(const std::string& name, const std::vector<scenes::SensorParam>& overrides) {
  const fs::path file = SensorPresetDir() / (name + ".yaml");
  std::error_code ec;
  if (name.empty() || name.find('/') != std::string::npos || !fs::exists(file, ec))
    return Status::Fail("unknown sensor '" + name + "' (valid: " + Join(SensorNames()) + ")");
  return LoadSensor(file, overrides);
}

Result<std::unique_ptr<Sensor>> LoadSensor(const fs::path& file, const std::vector<scenes::SensorParam>& overrides) {
  auto preset = LoadPreset(file);
  if (!preset.ok()) return preset.status();
  const Preset& p = preset.value();
  const auto& kinds = SensorKinds();
  const auto kind = std::find_if(kinds.begin(), kinds.end(), [&](const SensorKind& k) { return k.name == p.kind; });
  if (kind == kinds.end()) {
    std::vector<std::string> names;
    for (const auto& k : kinds) names.push_back(k.name);
    return Status::Fail(file.string() + ": unknown sensor kind '" + p.kind + "' (valid: " + Join(names) + ")");
  }
  std::unique_ptr<Sensor> sensor = kind->make();
  sensor->SetIdentity(p.name, p.kind, file.string());
  for (const auto& set : {std::cref(p.params), std::cref(overrides)})
    for (const auto& o : set.get())
      if (Status s = sensor->params().Set(o.key, o.value, o.where); !s) return s;
  if (Status s = sensor->Validate(); !s) return Status::Fail("sensor '" + p.name + "': " + s.message());
  return sensor;
}

Result<std::unique_ptr<Sensor>> MakeSceneSensor(const scenes::Scene& scene, const std::string& model_override,
                                                const std::vector<scenes::SensorParam>& overrides) {
  std::vector<scenes::SensorParam> all = scene.sensor.params;
  all.insert(all.end(), overrides.begin(), overrides.end());
  return MakeSensor(model_override.empty() ? scene.sensor.model : model_override, all);
}

Result<scenes::SensorParam> ParseParamAssignment(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    return Status::Fail("--set '" + text + "': expected KEY=VALUE (e.g. --set baseline_m=0.08)");
  return scenes::SensorParam{text.substr(0, eq), text.substr(eq + 1), "--set " + text.substr(0, eq)};
}

// -------------------------------------------------------------------------------------------- scan
core::Pose SensorPose(const scenes::SensorView& view) {
  const Eigen::Vector3d dir = (view.look_at - view.position).normalized();
  const Eigen::Vector3d up = std::abs(dir.z()) > 0.999 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  return core::LookAt(view.position, view.look_at, up);
}
core::Pose SensorPose(const scenes::SensorSpec& sensor) { return SensorPose(scenes::SensorView{sensor.position, sensor.look_at}); }

Scan ScanScene(const scenes::Scene& scene, const SceneRaycaster& raycaster, const Sensor& sensor,
               const core::Pose& X_WS, const ScanOptions& options) {
  if (Status s = sensor.Validate(); !s) throw core::Error(s.message());
  Scan scan;
  scan.sensor = sensor.Info();
  scan.options = options;
  scan.scene_name = scene.name;
  scan.scene_source = scene.source;
  if (scene.support) scan.label_names.emplace_back(core::kLabelSupport, "support");
  for (const auto& o : scene.objects) scan.label_names.emplace_back(o.label, o.name);
  scan.cloud = sensor.Acquire(raycaster, X_WS, options);
  scan.cloud.CheckConsistent();
  for (std::size_t i = 0; i < scan.cloud.size(); ++i) scan.returns += scan.cloud.valid(i) ? 1 : 0;
  return scan;
}

Status WriteScan(const fs::path& pcd_path, const Scan& scan) {
  using nlohmann::json;
  const Eigen::Quaterniond q(scan.cloud.X_WS.linear());
  json labels = json::object();
  labels["0"] = "none";
  for (const auto& [label, name] : scan.label_names) labels[std::to_string(label)] = name;
  const Eigen::Vector3d p = scan.cloud.X_WS.translation();
  json params = json::object();
  for (const auto& v : scan.sensor.params) {
    switch (v.type) {
      case Params::Type::kNumber: params[v.key] = std::strtod(v.text.c_str(), nullptr); break;
      case Params::Type::kInteger: params[v.key] = std::stoi(v.text); break;
      case Params::Type::kBool: params[v.key] = v.text == "true"; break;
      case Params::Type::kString: params[v.key] = v.text; break;
    }
  }
  json j = {{"format", "s2g-scan/1"},
            {"pcd", pcd_path.filename().string()},
            {"frame", "world, metres"},
            {"scene", {{"name", scan.scene_name}, {"source", scan.scene_source}}},
            {"seed", scan.options.seed},
            {"noise", scan.options.noise},
            {"sensor",
             {{"model", scan.sensor.name},
              {"kind", scan.sensor.kind},
              {"preset", fs::path(scan.sensor.preset).filename().string()},
              {"parameters", params}}},
            {"X_WS", {{"position", {p.x(), p.y(), p.z()}}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}}},
            {"organized", scan.cloud.organized()},
            {"fields", {"x", "y", "z", "label"}},
            {"returns", scan.returns},
            {"labels", labels}};
  if (!scan.cloud.view.empty()) j["fields"].push_back("view");
  if (!scan.cloud.part.empty()) {
    j["fields"].push_back("part");
    j["parts"] = {{"box", "0..5 = -x, +x, -y, +y, -z, +z faces of the box frame"},
                  {"cylinder", "0 side, 1 bottom, 2 top"},
                  {"cone", "0 side, 1 base"},
                  {"lathe", "0 side"},
                  {"sphere", "0"},
                  {"mesh", "0"}};
  }
  for (const auto& [key, text] : scan.extra_json) j[key] = json::parse(text);
  fs::path json_path = pcd_path;
  json_path.replace_extension(".json");
  return core::WriteAtomically(pcd_path, [&](const fs::path& tmp) {
    if (Status st = core::WritePcd(tmp, scan.cloud); !st) return st;
    return core::WriteTextFile(json_path, j.dump(2) + "\n");
  });
}

}  // namespace s2g::sim
