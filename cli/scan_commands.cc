// s2g scenes, s2g scan.
#include <cmath>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "s2g/sim/multi_view.h"
#include "s2g/sim/sensor.h"

namespace s2g::cli {

void AddScenesCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("scenes", "List or show the built-in scenes (any generated/tabletop-<seed> or generated/settled-<seed> too)");
  cmd->require_subcommand(1);
  OnRun(cmd->add_subcommand("list", "List built-in scene names (generated tabletops, not listed, load as generated/tabletop-<seed>)"), [] {
    for (const auto& n : scenes::BuiltinSceneNames()) std::cout << n << "\n";
  });
  auto* show = cmd->add_subcommand("show", "Show a scene: its objects, labels and ground-truth parameters");
  static std::string name;
  static bool yaml = false;
  show->add_option("SCENE", name, "built-in scene name, generated/tabletop-<seed>, generated/settled-<seed>[-n<N>], or scene file")->required();
  show->add_flag("--yaml", yaml, "print the scene as a scene file instead (e.g. a generated scene, to keep or edit)");
  OnRun(show, [] {
    const auto spec = Take(scenes::LoadSceneSpec(name));
    const auto scene = Take(scenes::CompileScene(spec));
    if (yaml) {
      std::cout << scenes::SceneSpecToYaml(spec);
      return;
    }
    std::cout << "scene " << scene.name << "  (" << scene.source << ")\n";
    if (scene.support)
      std::cout << "  label 1  support   box " << scene.support->size.transpose() << " m, top at z = "
                << -scene.support_plane->d << " m\n";
    for (std::size_t k = 0; k < scene.shelves.size(); ++k)
      std::cout << "  label 1  shelf " << k + 1 << "   box " << scene.shelves[k].size.transpose() << " m, top at z = "
                << scene.shelves[k].center.z() + scene.shelves[k].size.z() / 2 << " m\n";
    for (const auto& o : scene.objects) {
      const Eigen::Vector3d c = o.mesh.Bounds().center(), s = o.mesh.Bounds().sizes();
      std::cout << "  label " << o.label << "  " << o.name << "  " << scenes::ShapeName(o.shape) << "  centre ["
                << c.transpose() << "] m  extent [" << s.transpose() << "] m  " << o.mesh.num_faces()
                << " faces  mass " << o.mass_kg << " kg\n";
    }
    std::cout << "  sensor " << scene.sensor.model << " at [" << scene.sensor.position.transpose() << "] looking at ["
              << scene.sensor.look_at.transpose() << "]\n";
  });
}

namespace {
std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

struct ViewPoses {
  std::vector<core::Pose> poses;  // empty: a single-view scan
  std::string from;               // how the views were chosen, for the sidecar and the output line
};

// The views of a multi-view scan: --views K around the scene's pose, else the scene's sensor.views.
ViewPoses MultiViewPoses(const scenes::Scene& scene, bool views_given, int count, double arc_deg) {
  ViewPoses out;
  std::vector<scenes::SensorView> views;
  if (views_given) {
    if (count < 2)
      throw Failure("scan: --views must be >= 2 (a multi-view scan), got " + std::to_string(count));
    if (!(arc_deg > 0 && arc_deg < 360))
      throw Failure("scan: --view-arc-deg must lie in (0, 360), got " + Num(arc_deg));
    views = sim::ViewsAround({scene.sensor.position, scene.sensor.look_at}, count, arc_deg);
    std::ostringstream from;
    from << "around look_at over " << arc_deg << " deg";
    out.from = from.str();
  } else if (!scene.sensor.views.empty()) {
    views = scene.sensor.views;
    out.from = "from the scene file's sensor.views";
  }
  for (const auto& v : views) out.poses.push_back(sim::SensorPose(v));
  return out;
}
}  // namespace

void AddScanCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("scan", "Scan a scene with a simulated sensor; writes an organized PCD + JSON sidecar");
  struct Args {
    std::string scene, sensor, out;
    std::vector<std::string> set;
    std::uint64_t seed = 0;
    bool no_noise = false, list = false;
    int views = 0;  // 0: one view, or the scene's `views:`
    double sigma_mm = 1000.0 * sim::kDefaultRegistrationSigmaM;
    double sigma_deg = sim::kDefaultRegistrationSigmaDeg;
    double arc_deg = sim::kDefaultViewArcDeg;
  };
  static Args a;
  cmd->add_option("SCENE", a.scene, "built-in scene name (see `s2g scenes list`), generated/tabletop-<seed>, generated/settled-<seed>[-n<N>], or scene file");
  cmd->add_option("--sensor", a.sensor, "sensor preset (default: the scene's sensor block; see --list-sensors)");
  cmd->add_option("--set", a.set, "override a sensor parameter, KEY=VALUE (repeatable; see the preset files)");
  cmd->add_flag("--list-sensors", a.list, "print one line per sensor preset and exit");
  cmd->add_option("--seed", a.seed, "noise seed; the same seed gives the same bytes")->default_val(0);
  cmd->add_flag("--no-noise", a.no_noise, "an ideal sensor: no noise, quantisation or artifacts");
  cmd->add_option("-o,--output", a.out, "output PCD (the sidecar goes beside it as .json)");
  auto* views = cmd->add_option(
      "--views", a.views,
      "multi-view scan: K >= 2 views around the scene's look_at point (view 0 = the "
      "scene's pose), merged into one unorganized cloud with a view field; a scene "
      "that lists sensor.views is scanned from those without this option");
  auto* arc = cmd->add_option("--view-arc-deg", a.arc_deg,
                              "arc the --views spread over, about the vertical "
                              "axis through look_at, degrees")
                  ->default_val(sim::kDefaultViewArcDeg);
  auto* sigma_mm =
      cmd->add_option("--registration-sigma-mm", a.sigma_mm,
                      "multi-view: sigma of each axis of a view's translation error, mm (view 0 "
                      "is the reference; assumed default)")
          ->default_val(1000.0 * sim::kDefaultRegistrationSigmaM);
  auto* sigma_deg =
      cmd->add_option("--registration-sigma-deg", a.sigma_deg,
                      "multi-view: sigma of each axis of a view's rotation error about its sensor, "
                      "degrees (assumed default; --no-noise leaves it on, set 0 for none)")
          ->default_val(sim::kDefaultRegistrationSigmaDeg);
  OnRun(cmd, [views, arc, sigma_mm, sigma_deg] {
    if (a.list) {
      for (const auto& p : sim::SensorPresets())
        std::cout << p.name << "  kind=" << p.kind << "  " << p.summary << "  (" << p.file.string() << ")\n";
      return;
    }
    if (a.scene.empty()) throw Failure("scan: SCENE is required (or --list-sensors)");
    if (a.out.empty()) throw Failure("scan: --output is required");
    const auto spec = Take(scenes::LoadSceneSpec(a.scene));
    const auto scene = Take(scenes::CompileScene(spec));
    std::vector<scenes::SensorParam> overrides;
    for (const auto& s : a.set) overrides.push_back(Take(sim::ParseParamAssignment(s)));
    const auto sensor = Take(sim::MakeSceneSensor(scene, a.sensor, overrides));
    const sim::SceneRaycaster raycaster(scene);
    sim::ScanOptions opts;
    opts.seed = a.seed;
    opts.noise = !a.no_noise;
    const auto multi = MultiViewPoses(scene, views->count() > 0, a.views, a.arc_deg);
    if (multi.poses.empty()) {
      for (const auto* o : {arc, sigma_mm, sigma_deg})
        if (o->count() > 0)
          throw Failure("scan: " + o->get_name() +
                        " applies to multi-view scans (--views K, or sensor.views in the "
                        "scene file)");
      const auto scan =
          sim::ScanScene(scene, raycaster, *sensor, sim::SensorPose(scene.sensor), opts);
      Check(sim::WriteScan(a.out, scan));
      std::cout << "scan " << scene.name << " with " << sensor->name() << " (seed " << a.seed
                << "): " << scan.returns << " returns of " << scan.cloud.size() << " -> " << a.out
                << "\n";
      return;
    }
    if (!(a.sigma_mm >= 0 && std::isfinite(a.sigma_mm)))
      throw Failure("scan: --registration-sigma-mm must be finite and >= 0, got " +
                    Num(a.sigma_mm));
    if (!(a.sigma_deg >= 0 && std::isfinite(a.sigma_deg)))
      throw Failure("scan: --registration-sigma-deg must be finite and >= 0, got " +
                    Num(a.sigma_deg));
    sim::MultiViewOptions mv;
    mv.views = multi.poses;
    mv.registration_sigma_m = a.sigma_mm / 1000.0;
    mv.registration_sigma_deg = a.sigma_deg;
    mv.scan = opts;
    auto scan = sim::ScanViews(scene, raycaster, *sensor, mv);
    scan.extra_json.emplace_back("views_from", "\"" + multi.from + "\"");
    Check(sim::WriteScan(a.out, scan));
    std::cout << "scan " << scene.name << " with " << sensor->name() << " (seed " << a.seed << "), "
              << mv.views.size() << " views " << multi.from << ": " << scan.returns
              << " returns -> " << a.out << "\n";
  });
}

}  // namespace s2g::cli
