#include "s2g/eval/experiment.h"

#include "s2g/eval/grasp_transfer.h"
#include "s2g/modeling/export.h"

#include "s2g/eval/supervisor.h"
#include "s2g/modeling/supervised.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <map>
#include <nlohmann/json.hpp>
#include <mutex>
#include <set>
#include <thread>

#include <tbb/task_arena.h>

#include "s2g/core/io.h"
#include "s2g/core/mesh.h"
#include "s2g/core/yaml_reader.h"
#include "s2g_revision.h"  // generated: S2G_GIT_REVISION
#include "s2g/sim/multi_view.h"

namespace s2g::eval {
namespace fs = std::filesystem;
using core::Status;

namespace {
double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

Status ExperimentSpec::Validate() const {
  if (scenes.empty()) return Status::Fail("experiment '" + name + "': no scenes");
  if (sensors.empty()) return Status::Fail("experiment '" + name + "': no sensors");
  if (seeds.empty()) return Status::Fail("experiment '" + name + "': no seeds");
  if (methods.empty()) return Status::Fail("experiment '" + name + "': no methods");
  for (const auto& m : methods)
    if (m != "autonomous" && m != "supervised")
      return Status::Fail("experiment '" + name + "': unknown method '" + m + "' (known: autonomous, supervised)");
  if (views != "first" && views != "scene")
    return Status::Fail("experiment '" + name + "': views must be 'first' or 'scene', got '" + views + "'");
  if (grasps_per_object < 0) return Status::Fail("experiment '" + name + "': grasps_per_object must not be negative");
  if (grippers.empty()) return Status::Fail("experiment '" + name + "': no grippers");
  std::map<std::string, std::string> labels;
  for (const auto& g : grippers)
    if (const auto [at, fresh] = labels.emplace(GripperLabel(g), g); !fresh)
      return Status::Fail("experiment '" + name + "': grippers '" + at->second + "' and '" + g + "' have one name, '" + at->first + "'");
  if (Status s = grasp_trial.Validate(); !s) return Status::Fail("experiment '" + name + "': grasp: " + s.message());
  if (metric_samples < 100) return Status::Fail("experiment '" + name + "': metric_samples must be at least 100");
  if (noise.empty()) return Status::Fail("experiment '" + name + "': no noise multipliers");
  for (double k : noise)
    if (!(k >= 0) || !std::isfinite(k))
      return Status::Fail("experiment '" + name + "': noise multipliers must be finite and not negative, got " + std::to_string(k));
  return Status::Ok();
}

std::vector<TrialSpec> ExperimentSpec::Trials() const {
  std::vector<TrialSpec> t;
  for (const auto& sc : scenes)
    for (const auto& se : sensors)
      for (double k : noise)
        for (auto seed : seeds)
          for (const auto& m : methods)
            for (const auto& g : grippers) t.push_back({sc, se, seed, m, g, k});
  return t;
}

namespace {
std::string Slug(std::string s) {
  for (auto& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return s;
}
std::string SensorSeed(const TrialSpec& t, const std::string& sensor) {
  char noise[32];
  std::snprintf(noise, sizeof noise, "_noise%g", t.noise);
  return Slug(sensor) + (t.noise == 1.0 ? "" : Slug(noise)) + "_seed" + std::to_string(t.seed) +
         (t.method == "autonomous" ? "" : "_" + t.method) + (GripperLabel(t.gripper) == "panda" ? "" : "_" + Slug(GripperLabel(t.gripper)));
}
}  // namespace

std::string GripperLabel(const std::string& gripper) { return fs::path(gripper).stem().string(); }

fs::path TrialDir(const TrialSpec& t, const std::string& sensor) { return fs::path("trials") / Slug(t.scene) / SensorSeed(t, sensor); }

ExperimentSpec DefaultExperiment() {
  ExperimentSpec e;
  e.scenes = {"tabletop/box_can", "tabletop/mixed", "industrial/corner_pipes"};
  e.methods = {"autonomous", "supervised"};
  return e;
}

namespace {
// The grasp trials' settings an experiment file may set (`grasp:`), each a grasp::TrialOptions field
// of the same name and meaning (grasp/trial.h has their defaults and sources).
constexpr std::pair<const char*, double grasp::TrialOptions::*> kGraspSettings[] = {
    {"friction", &grasp::TrialOptions::friction},
    {"friction_sigma", &grasp::TrialOptions::friction_sigma},
    {"placement_noise_m", &grasp::TrialOptions::placement_noise_m},
    {"placement_noise_rad", &grasp::TrialOptions::placement_noise_rad},
    {"grip_force_n", &grasp::TrialOptions::grip_force_n},
    {"lift_m", &grasp::TrialOptions::lift_m},
    {"shake_amplitude_m", &grasp::TrialOptions::shake_amplitude_m},
    {"hold_s", &grasp::TrialOptions::hold_s},
    {"min_lift_fraction", &grasp::TrialOptions::min_lift_fraction},
    {"max_slip_m", &grasp::TrialOptions::max_slip_m},
};

// Throws core::YamlError naming the line and the key.
void ReadGraspSettings(const core::YamlReader& r, const YAML::Node& node, grasp::TrialOptions& out) {
  std::set<std::string> allowed;
  for (const auto& [key, field] : kGraspSettings) allowed.insert(key);
  r.CheckKeys(node, "grasp", allowed);
  for (const auto& [key, field] : kGraspSettings)
    if (node[key]) out.*field = r.Number(node[key], std::string("grasp.") + key);
  if (Status s = out.Validate(); !s) r.Fail(node, "grasp", s.message());
}

nlohmann::json GraspSettingsJson(const grasp::TrialOptions& o) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, field] : kGraspSettings) j[key] = o.*field;
  return j;
}
}  // namespace

core::Result<ExperimentSpec> LoadExperiment(const fs::path& path) {
  auto text = core::ReadTextFile(path);
  if (!text.ok()) return text.status();
  const std::string src = path.string();
  ExperimentSpec e;
  try {
    const YAML::Node root = YAML::Load(text.value());
    if (!root.IsMap()) return Status::Fail(src + ": expected a mapping of keys");
    const std::set<std::string> keys = {"name",   "scenes",  "sensors",          "noise",  "seeds",          "method",
                                        "methods", "views", "grasps_per_object", "gripper", "grippers", "grasp",
                                        "metric_samples", "sensor_page_scene"};
    for (const auto& kv : root) {
      const std::string k = kv.first.as<std::string>();
      if (!keys.count(k)) return Status::Fail(src + ":" + std::to_string(kv.first.Mark().line + 1) + ": " + core::UnknownKey(k, keys));
    }
    const core::YamlReader r(src);
    // A list of the values `read` takes from each element ("key[i]" in messages).
    const auto list = [&](const char* key, auto& out, auto read) {
      const YAML::Node node = root[key];
      if (!node) return;
      if (!node.IsSequence()) r.Fail(node, key, "expected a list");
      out.clear();
      for (std::size_t i = 0; i < node.size(); ++i) out.push_back(read(node[i], std::string(key) + "[" + std::to_string(i) + "]"));
    };
    const auto text = [&](const YAML::Node& n, const std::string& where) { return r.NonEmptyString(n, where); };
    // A seed: a decimal integer in 0 .. 2^64 - 1.
    const auto seed = [&](const YAML::Node& n, const std::string& where) -> std::uint64_t {
      const std::string v = n.IsScalar() ? n.Scalar() : "";
      const bool digits = !v.empty() && v.size() <= 20 && std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; });
      if (digits && (v.size() < 20 || v <= "18446744073709551615")) return std::stoull(v);
      r.Fail(n, where, "expected a seed, an integer from 0 to 18446744073709551615, got '" + v + "'");
    };
    const auto count = [&](const char* key, auto& out) {
      if (const YAML::Node n = root[key]) {
        const int v = r.Integer(n, key);
        if (v < 0) r.Fail(n, key, "must not be negative, got " + n.Scalar());
        out = static_cast<std::decay_t<decltype(out)>>(v);
      }
    };
    if (root["name"]) e.name = text(root["name"], "name");
    else e.name = path.stem().string();
    list("scenes", e.scenes, text);
    list("sensors", e.sensors, text);
    list("seeds", e.seeds, seed);
    list("noise", e.noise, [&](const YAML::Node& n, const std::string& where) { return r.NonNegative(n, where); });
    if (root["method"] && root["methods"]) r.Fail(root["methods"], "methods", "give method or methods, not both");
    if (root["method"]) e.methods = {text(root["method"], "method")};
    list("methods", e.methods, text);
    if (root["views"]) e.views = text(root["views"], "views");
    count("grasps_per_object", e.grasps_per_object);
    if (root["gripper"] && root["grippers"]) r.Fail(root["grippers"], "grippers", "give gripper or grippers, not both");
    if (root["gripper"]) e.grippers = {text(root["gripper"], "gripper")};
    list("grippers", e.grippers, text);
    const char* gripper_key = root["gripper"] ? "gripper" : "grippers";
    for (std::string& g : e.grippers) {
      auto loaded = grasp::LoadGripper(g);
      std::error_code no_throw;  // a name the file system cannot take is not there (fuzz_experiment)
      if (const fs::path beside = path.parent_path() / g; !loaded.ok() && fs::exists(beside, no_throw)) {
        g = beside.string();
        loaded = grasp::LoadGripper(g);
      }
      if (!loaded.ok()) r.Fail(root[gripper_key], gripper_key, loaded.status().message());
    }
    if (const YAML::Node g = root["grasp"]) ReadGraspSettings(r, g, e.grasp_trial);
    count("metric_samples", e.metric_samples);
    if (root["sensor_page_scene"]) e.sensor_page_scene = text(root["sensor_page_scene"], "sensor_page_scene");
  } catch (const core::YamlError& ex) {
    return Status::Fail(ex.message);
  } catch (const YAML::Exception& ex) {
    return Status::Fail(src + ":" + std::to_string(ex.mark.line + 1) + ": " + ex.msg);
  }
  if (Status s = e.Validate(); !s) return Status::Fail(src + ": " + s.message());
  for (const auto& sc : e.scenes) {
    auto spec = scenes::LoadSceneSpec(sc);
    if (!spec.ok()) return Status::Fail(src + ": scenes: " + spec.status().message());
  }
  if (auto spec = scenes::LoadSceneSpec(e.sensor_page_scene); !spec.ok())
    return Status::Fail(src + ": sensor_page_scene: " + spec.status().message());
  for (const auto& se : e.sensors) {
    auto s = sim::MakeSensor(se);
    if (!s.ok()) return Status::Fail(src + ": sensors: " + s.status().message());
  }
  return e;
}

// ------------------------------------------------------------------------------------------ grasps
std::uint64_t GraspTrialSeed(std::uint64_t seed, std::uint32_t label, std::size_t rank) {
  return seed * 7919 + label * 31 + rank;
}

grasp::TrialScene GroundTruthTrialScene(const scenes::Scene& scene, std::uint32_t target_label) {
  grasp::TrialScene world;
  bool found = false;
  for (const scenes::SceneObject& o : scene.objects) {
    if (o.label == target_label) {
      world.target = world.bodies.size();
      found = true;
    }
    world.bodies.push_back({o.name, o.mesh, o.shape == scenes::Shape::kTerrain ? 0.0 : o.mass_kg});
  }
  if (!found) throw core::Error("GroundTruthTrialScene: no object with label " + std::to_string(target_label));
  if (scene.support) world.static_boxes.push_back({"support", *scene.support});
  for (std::size_t i = 0; i < scene.shelves.size(); ++i)
    world.static_boxes.push_back({"shelf " + std::to_string(i + 1), scene.shelves[i]});
  // A freely placed target stands on the ground at its lowest point: give it a ground slab unless
  // a board's top is that plane.
  const scenes::SceneObject& target = scene.objects[world.target];
  world.up = target.stands_on.normal.normalized();
  bool on_board = false;
  for (const auto& [name, box] : world.static_boxes) {
    const Eigen::Vector3d top = box.center + 0.5 * box.size.z() * box.rotation.col(2);
    on_board = on_board || std::abs(target.stands_on.SignedDistance(top)) < 1e-6;
  }
  if (!on_board) {
    const grasp::TrialScene ground = grasp::SingleObjectScene(target.mesh, target.mass_kg, target.stands_on);
    world.static_boxes.push_back({"ground", ground.static_boxes.front().second});
  }
  return world;
}

/// A slab whose face lies in `plane` (within 1 cm): the plane an object stands on.
bool OnPlane(const core::TriangleMesh& slab, const core::Plane& plane) {
  const Eigen::VectorXd d = (plane.normal.transpose() * slab.vertices).transpose().array() + plane.d;
  return d.cwiseAbs().minCoeff() < 0.01 && d.maxCoeff() < 0.01 + 1e-9;
}

std::vector<core::TriangleMesh> PlanningObstacles(const modeling::WorldModel& world, std::size_t i) {
  std::vector<core::TriangleMesh> obstacles;
  const modeling::ModeledObject& object = world.objects.at(i);
  for (std::size_t j = 0; j < world.objects.size(); ++j) {
    if (j == i) continue;
    const modeling::ModeledObject& o = world.objects[j];
    const auto* plane = std::get_if<modeling::BoundedPlane>(&o.params);
    if (!plane) {
      obstacles.push_back(o.mesh);
      continue;
    }
    const auto slab = modeling::PlaneSlab(*plane);
    if (!slab.ok()) continue;
    core::TriangleMesh mesh = core::MakeBoxMesh(slab.value());
    if (!OnPlane(mesh, object.stands_on)) obstacles.push_back(std::move(mesh));
  }
  return obstacles;
}

std::optional<double> PlannedContactError(const grasp::Grasp& g, const grasp::TrialResult& t) {
  if (!t.pad_a_at_touch || !t.pad_b_at_touch) return std::nullopt;
  if (!g.flex_rad.empty()) return std::nullopt;
  return 0.5 * ((*t.pad_a_at_touch - g.contact_a).norm() + (*t.pad_b_at_touch - g.contact_b).norm());
}

GraspRun PlanAndRunGrasps(const scenes::Scene& scene, const modeling::WorldModel& world, const GraspRunOptions& o) {
  GraspRun run;
  run.gripper = o.gripper.name;
  if (world.support_planes.empty()) return run;
  const auto match = MatchObjects(scene, world, 0.03);
  for (std::size_t i = 0; i < world.objects.size(); ++i) {
    const auto& m = world.objects[i];
    if (m.type() == "plane") continue;
    const scenes::SceneObject* gt = scene.FindObject(match[i]);
    GraspPlanSummary summary;
    summary.model_label = m.label;
    summary.object_name = gt ? gt->name : "";
    core::Rng rng(o.seed, 1000 + m.label);
    const std::vector<core::TriangleMesh> obstacles = PlanningObstacles(world, i);
    std::vector<const core::TriangleMesh*> others;
    for (const core::TriangleMesh& o : obstacles) others.push_back(&o);
    grasp::GraspPlanOptions plan_options = o.plan;
    plan_options.approach_m = o.trial.pre_grasp_m;
    const grasp::GraspPlan plan = grasp::PlanGrasps(m.mesh, m.stands_on, others, o.gripper, plan_options, rng);
    summary.sampled = plan.sampled;
    summary.collision_free = plan.collision_free;
    summary.force_closed = plan.force_closed;
    if (plan.force_closed > 0) {
      std::vector<double> robust;
      for (int k = 0; k < plan.force_closed; ++k) robust.push_back(plan.grasps[static_cast<std::size_t>(k)].robust_epsilon);
      std::sort(robust.begin(), robust.end());
      auto at = [&](double q) { return robust[static_cast<std::size_t>(std::lround(q * static_cast<double>(robust.size() - 1)))]; };
      summary.robust_epsilon_p10 = at(0.1);
      summary.robust_epsilon_p50 = at(0.5);
      summary.robust_epsilon_p90 = at(0.9);
    }
    summary.status = plan.status.message();
    run.plans.push_back(summary);
    if (!gt || !plan.status.ok()) continue;
    const grasp::TrialScene world_gt = GroundTruthTrialScene(scene, gt->label);
    std::vector<grasp::Grasp> grasps;
    std::vector<std::uint64_t> seeds;
    for (std::size_t r = 0; r < plan.grasps.size() && static_cast<int>(grasps.size()) < o.grasps_per_object; ++r) {
      const grasp::Grasp& g = plan.grasps[r];
      if (!g.collision_free || g.epsilon <= 0) break;  // sorted: the rest are worse
      grasps.push_back(g);
      seeds.push_back(GraspTrialSeed(o.seed, m.label, r));
    }
    const auto trials = grasp::RunGraspTrials(world_gt, o.gripper, grasps, o.trial, seeds, o.threads);
    for (std::size_t r = 0; r < grasps.size(); ++r) {
      GraspOutcome out;
      out.object_name = gt->name;
      out.model_label = m.label;
      out.rank = static_cast<int>(r);
      out.grasp = grasps[r];
      out.trial = trials[r];
      out.eps_on_gt = grasp::EpsilonOn(gt->mesh, grasps[r], o.gripper, plan_options);
      out.contact_error_m = PlannedContactError(grasps[r], trials[r]);
      run.outcomes.push_back(out);
    }
  }
  return run;
}

GraspRunFigures SummarizeGrasps(const GraspRun& run) {
  GraspRunFigures f;
  double eps = 0.0, contact = 0.0;
  int touched = 0;
  for (const GraspOutcome& g : run.outcomes) {
    ++f.trials;
    f.successes += g.trial.success;
    eps += g.eps_on_gt;
    if (g.contact_error_m) {
      contact += *g.contact_error_m;
      ++touched;
    }
  }
  if (f.trials == 0) return f;
  std::tie(f.ci95_lo, f.ci95_hi) = WilsonInterval(f.successes, f.trials);
  f.mean_eps_on_gt = eps / f.trials;
  if (touched > 0) f.mean_contact_error_m = contact / touched;
  return f;
}

std::string GraspRunToJson(const GraspRun& run) {
  using nlohmann::json;
  auto v3 = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json plans = json::array(), grasps = json::array();
  for (const auto& p : run.plans)
    plans.push_back({{"model_label", p.model_label}, {"object", p.object_name}, {"sampled", p.sampled},
                     {"collision_free", p.collision_free}, {"force_closed", p.force_closed},
                     {"robust_epsilon_p10_p50_p90", {p.robust_epsilon_p10, p.robust_epsilon_p50, p.robust_epsilon_p90}},
                     {"status", p.status}});
  for (const auto& g : run.outcomes) {
    const Eigen::Quaterniond q(g.grasp.X_WG.linear());
    // Hands of flexing fingers: every finger's contact, the spread and the fingers' flex angles.
    json contacts = {v3(g.grasp.contact_a), v3(g.grasp.contact_b)};
    if (!g.grasp.contacts.empty()) {
      contacts = json::array();
      for (const grasp::Contact& c : g.grasp.contacts) contacts.push_back(v3(c.position));
    }
    json entry = {{"object", g.object_name},
                      {"model_label", g.model_label},
                      {"rank", g.rank},
                      {"epsilon", g.grasp.epsilon},
                      {"robust_epsilon", g.grasp.robust_epsilon},
                      {"min_friction", g.grasp.min_friction},
                      {"width_m", g.grasp.width_m},
                      {"X_WG", {{"position", v3(g.grasp.X_WG.translation())}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}}},
                      {"contacts", contacts},
                      {"success", g.trial.success},
                      {"object_lift_m", g.trial.object_lift_m},
                      {"outcome", grasp::TrialFailureName(g.trial.failure)},
                      {"collided_with", g.trial.collided_with},
                      {"slip_m", g.trial.slip_m},
                      {"drop_time_s", g.trial.drop_time_s ? json(*g.trial.drop_time_s) : json(nullptr)},
                      {"friction", g.trial.friction},
                      {"epsilon_on_gt", g.eps_on_gt},
                      {"contact_error_m", g.contact_error_m ? json(*g.contact_error_m) : json(nullptr)},
                      {"message", g.trial.message}};
    if (!g.grasp.flex_rad.empty()) {
      entry["spread_rad"] = g.grasp.spread_rad;
      entry["flex_rad"] = g.grasp.flex_rad;
      entry["fingers_touching"] = g.trial.fingers_touching;
    }
    grasps.push_back(entry);
  }
  return json({{"format", "s2g-grasps/1"}, {"gripper", run.gripper}, {"plans", plans}, {"grasps", grasps}}).dump(2) + "\n";
}

// ------------------------------------------------------------------------------------------ trials
TrialOutcome RunTrial(const TrialSpec& t, const ExperimentSpec& e) {
  TrialOutcome out;
  out.spec = t;
  auto spec = scenes::LoadSceneSpec(t.scene);
  if (!spec.ok()) {
    out.status = spec.status();
    return out;
  }
  auto scene = scenes::CompileScene(spec.value());
  if (!scene.ok()) {
    out.status = scene.status();
    return out;
  }
  out.scene = std::move(scene).value();
  const auto gripper = grasp::LoadGripper(t.gripper);
  if (!gripper.ok()) {
    out.status = gripper.status();
    return out;
  }
  auto sensor = sim::MakeSceneSensor(out.scene, t.sensor);
  if (!sensor.ok()) {
    out.status = sensor.status();
    return out;
  }
  if (Status s = sensor.value()->params().ScaleNoise(t.noise); !s || !(s = sensor.value()->Validate())) {
    out.status = Status::Fail("sensor " + sensor.value()->name() + " at noise x" + std::to_string(t.noise) + ": " + s.message());
    return out;
  }
  auto t0 = std::chrono::steady_clock::now();
  {
    const sim::SceneRaycaster rc(out.scene);
    sim::ScanOptions so;
    so.seed = t.seed;
    if (e.views == "scene" && !out.scene.sensor.views.empty()) {
      sim::MultiViewOptions mv;
      for (const auto& v : out.scene.sensor.views) mv.views.push_back(sim::SensorPose(v));
      mv.scan = so;
      out.scan = sim::ScanViews(out.scene, rc, *sensor.value(), mv);
    } else {
      out.scan = sim::ScanScene(out.scene, rc, *sensor.value(), sim::SensorPose(out.scene.sensor), so);
    }
  }
  out.seconds_scan = Since(t0);
  t0 = std::chrono::steady_clock::now();
  if (t.method == "supervised") {
    auto sup = Supervise(out.scene, out.scan.cloud, {});
    if (!sup.ok()) {
      out.status = sup.status();
      return out;
    }
    auto r = modeling::ModelSupervised(out.scan.cloud, sup.value().seeds, {});
    out.model.world = std::move(r.world);
    out.model.segments = out.scan.cloud;
    out.model.segments.label = std::move(r.segment);
  } else {
    modeling::AutonomousOptions mo;
    mo.seed = t.seed;
    mo.up = Eigen::Vector3d::UnitZ();  // s2g scans are in the world frame, z up
    out.model = modeling::ModelScan(out.scan.cloud, mo);
  }
  out.seconds_model = Since(t0);
  if (!out.model.status.ok()) {
    out.status = out.model.status;
    return out;
  }
  t0 = std::chrono::steady_clock::now();
  GraspRunOptions go;
  go.grasps_per_object = e.grasps_per_object;
  go.gripper = gripper.value();
  go.trial = e.grasp_trial;
  go.seed = t.seed;
  out.grasps = PlanAndRunGrasps(out.scene, out.model.world, go);
  out.seconds_grasp = Since(t0);
  t0 = std::chrono::steady_clock::now();
  SceneEvalOptions eo;
  eo.distances.samples = e.metric_samples;
  eo.distances.seed = t.seed;
  out.metrics = EvaluateWorld(out.scene, out.model.world, &out.scan.cloud, &out.model.segments, eo);
  AddGraspResults(out.grasps, out.metrics);
  out.seconds_eval = Since(t0);
  out.metrics.timing_s = {{"scan", out.seconds_scan}, {"model", out.seconds_model}, {"grasp", out.seconds_grasp},
                          {"eval", out.seconds_eval}};
  out.status = out.metrics.status;
  return out;
}

Status WriteTrialArtifacts(const fs::path& dir, const TrialOutcome& o) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::Fail(dir.string() + ": cannot create: " + ec.message());
  if (Status s = sim::WriteScan(dir / "scan.pcd", o.scan); !s) return s;
  if (!o.model.status.ok()) return Status::Ok();
  if (Status s = modeling::WriteWorldModel(dir / "model", o.model.world, o.model.segments); !s) return s;
  if (Status s = core::WriteTextFile(dir / "grasps.json", GraspRunToJson(o.grasps)); !s) return s;
  if (Status s = core::WriteTextFile(dir / "metrics.json", MetricsToJson(o.metrics)); !s) return s;
  return core::WriteTextFile(TimingsPath(dir / "metrics.json"), TimingsToJson(o.metrics.timing_s));
}

void AddGraspResults(const GraspRun& run, SceneMetrics& metrics) {
  metrics.grasps = SummarizeGrasps(run);
  for (ObjectMetrics& m : metrics.objects) {
    m.grasps_tried = m.grasps_held = 0;
    for (const GraspOutcome& g : run.outcomes)
      if (g.object_name == m.name) {
        ++*m.grasps_tried;
        *m.grasps_held += g.trial.success;
      }
  }
}

namespace {
// A failed trial's error, or the reason an ok trial's model is empty (the scan held no scene), or "".
std::string TrialMessage(const TrialOutcome& o) {
  if (!o.status.ok()) return o.status.message();
  return o.model.world.empty_reason.empty() ? "" : "empty model: " + o.model.world.empty_reason;
}
}  // namespace

TrialRecord MakeTrialRecord(const TrialOutcome& o, const std::string& run_id, std::int64_t trial_id, const std::string& artifacts) {
  TrialRecord r;
  r.trial = {run_id,   trial_id, o.spec.scene, o.scan.sensor.name, o.spec.seed, o.spec.method, GripperLabel(o.spec.gripper), o.spec.noise, o.status.ok() ? "ok" : "failed",
             TrialMessage(o), artifacts};
  for (const ObjectMetrics& m : o.metrics.objects) r.objects.push_back({m.name, m.gt_type, m.model_type});
  r.measurements = Measure(o.metrics);
  r.timings = {{"scan", o.seconds_scan}, {"model", o.seconds_model}, {"grasp", o.seconds_grasp}, {"eval", o.seconds_eval}};
  // Numbered per ground-truth object: when the model splits an object in several pieces, each piece's
  // grasps count on from the previous piece's.
  std::map<std::string, std::int64_t> next;
  for (const auto& g : o.grasps.outcomes)
    r.grasps.push_back({g.object_name, next[g.object_name]++, g.grasp.epsilon, g.trial.success, g.trial.object_lift_m, g.eps_on_gt,
                        g.contact_error_m ? std::optional<double>(1000.0 * *g.contact_error_m) : std::nullopt,
                        grasp::TrialFailureName(g.trial.failure)});
  return r;
}

core::Result<Shard> ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  const auto fail = [&] { return Status::Fail("--shard: expected i/N with 0 <= i < N (e.g. 0/4), got '" + text + "'"); };
  if (slash == std::string::npos) return fail();
  try {
    std::size_t used_i = 0, used_n = 0;
    const std::string is = text.substr(0, slash), ns = text.substr(slash + 1);
    const unsigned long i = std::stoul(is, &used_i), n = std::stoul(ns, &used_n);
    if (used_i != is.size() || used_n != ns.size() || n == 0 || i >= n || is[0] == '-' || ns[0] == '-') return fail();
    return Shard{i, n};
  } catch (const std::exception&) {
    return fail();
  }
}

namespace {
/// The latest run in `store` of this configuration and code, when it has fewer trials than
/// `expected`: its id into `run_id` and its finished trials' ids into `done`. Leaves both empty
/// otherwise (finished, other configuration or code, or none).
Status FindUnfinishedRun(const ResultsStore& store, const std::string& config_hash, const std::string& code,
                         std::size_t expected, std::string& run_id, std::set<std::int64_t>& done) {
  const auto runs = store.Runs();
  if (!runs.ok()) return runs.status();
  for (auto it = runs.value().rbegin(); it != runs.value().rend(); ++it) {
    if (it->config_hash != config_hash || it->git_describe != code) continue;
    const auto rows = store.Trials(it->run_id);
    if (!rows.ok()) return rows.status();
    if (rows.value().size() >= expected) return Status::Ok();
    run_id = it->run_id;
    for (const TrialRow& r : rows.value()) done.insert(r.trial_id);
    return Status::Ok();
  }
  return Status::Ok();
}
}  // namespace

ExperimentResult RunExperiment(const ExperimentSpec& spec, const fs::path& out_dir,
                               const std::function<void(std::size_t, std::size_t, const TrialOutcome&)>& progress,
                               const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  ExperimentResult res;
  if (Status s = spec.Validate(); !s) {
    res.status = s;
    return res;
  }
  if (options.shard.count == 0 || options.shard.index >= options.shard.count) {
    res.status = Status::Fail("RunExperiment: shard " + std::to_string(options.shard.index) + "/" + std::to_string(options.shard.count) +
                              " is not one of 0.." + std::to_string(options.shard.count) + "-1");
    return res;
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    res.status = Status::Fail(out_dir.string() + ": cannot create: " + ec.message());
    return res;
  }
  res.database = out_dir / "results.sqlite";
  auto store = ResultsStore::Open(res.database.string());
  if (!store.ok()) {
    res.status = store.status();
    return res;
  }
  const std::string config = ConfigJson(spec);
  // This shard's slice of the sweep: trial i when i mod N = index. A trial keeps its index in the
  // whole sweep as its id, so shards merge into the run one process would have made.
  const auto sweep = spec.Trials();
  std::vector<std::size_t> mine;
  for (std::size_t i = options.shard.index; i < sweep.size(); i += options.shard.count) mine.push_back(i);
  res.total = mine.size();
  std::set<std::int64_t> done;
  if (Status s = FindUnfinishedRun(store.value(), ConfigHash(config), S2G_GIT_REVISION, mine.size(), res.run_id, done); !s) {
    res.status = s;
    return res;
  }
  res.resumed = done.size();
  if (res.run_id.empty()) {
    // <name>-<k>, the first k free: no clock in the results (the start time goes with the timings).
    for (int k = 1; res.run_id.empty(); ++k) {
      const std::string id = spec.name + "-" + std::to_string(k);
      auto taken = store.value().HasRun(id);
      if (!taken.ok()) {
        res.status = taken.status();
        return res;
      }
      if (!taken.value()) res.run_id = id;
    }
    if (Status s = store.value().InsertRun({res.run_id, CurrentUtcTimestamp(), spec.name, S2G_GIT_REVISION, config, ConfigHash(config)});
        !s) {
      res.status = s;
      return res;
    }
  }
  std::vector<std::size_t> todo;
  for (std::size_t i : mine)
    if (!done.count(static_cast<std::int64_t>(i))) todo.push_back(i);
  // Trials in parallel; each writes its artifacts as it ends, and the records go into the database
  // in sweep order (a trial's once every earlier one's is in, each in one transaction), so the
  // database is the same whatever the number of threads. A run stopped part-way reruns the trials
  // whose records were not in yet.
  std::mutex mutex;
  std::size_t finished = res.resumed, next_record = 0;
  std::map<std::size_t, TrialRecord> waiting;  // finished trials' records by their place in `todo`
  const auto run_one = [&](std::size_t k) {
    const std::size_t i = todo[k];
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!res.status.ok()) return;
    }
    TrialOutcome o = RunTrial(sweep[i], spec);
    const fs::path rel = TrialDir(sweep[i], o.scan.sensor.name);
    Status s = WriteTrialArtifacts(out_dir / rel, o);
    std::lock_guard<std::mutex> lock(mutex);
    if (s) waiting.emplace(k, MakeTrialRecord(o, res.run_id, static_cast<std::int64_t>(i), rel.generic_string()));
    for (auto next = waiting.find(next_record); s && next != waiting.end(); next = waiting.find(++next_record)) {
      s = store.value().InsertTrial(next->second);
      waiting.erase(next);
    }
    if (!s) {
      if (res.status.ok()) res.status = s;
      return;
    }
    ++res.ran;
    if (progress) progress(finished++, mine.size(), o);
  };
  // Each worker takes the next trial in sweep order, so that the trials running or waiting for an
  // earlier one are about as many as the workers, and memory stays level however long the sweep. (A
  // parallel_for over the trials gave each worker a half of them: the second half's records then
  // waited in memory until the first half was done, 9 KiB a trial, and a worker waiting inside a
  // trial could steal a whole range of others.) The workers are threads of their own, each holding a
  // slot of the arena, whose tasks (the trials' own parallel loops) they alone run.
  const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  std::atomic<std::size_t> next_trial{0};
  std::exception_ptr failure;  // the first exception of a worker, rethrown here
  tbb::task_arena arena(threads, static_cast<unsigned>(threads));
  const auto work = [&] {
    try {
      arena.execute([&] {
        for (std::size_t k; (k = next_trial++) < todo.size();) run_one(k);
      });
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
      next_trial = todo.size();  // the others stop after their trial
    }
  };
  std::vector<std::thread> workers;
  for (int w = 1; w < threads; ++w) workers.emplace_back(work);
  work();
  for (std::thread& t : workers) t.join();
  if (failure) std::rethrow_exception(failure);
  res.seconds = Since(t0);
  return res;
}

std::string ConfigJson(const ExperimentSpec& spec) {
  const nlohmann::json cfg = {{"name", spec.name}, {"scenes", spec.scenes}, {"sensors", spec.sensors}, {"noise", spec.noise}, {"seeds", spec.seeds},
                              {"methods", spec.methods}, {"views", spec.views}, {"grasps_per_object", spec.grasps_per_object},
                              {"metric_samples", spec.metric_samples}, {"grippers", spec.grippers}, {"grasp", GraspSettingsJson(spec.grasp_trial)},
                              {"sensor_page_scene", spec.sensor_page_scene}};
  return cfg.dump();
}

}  // namespace s2g::eval
