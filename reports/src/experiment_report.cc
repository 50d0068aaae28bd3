#include "s2g/reports/experiment_report.h"

#include <cmath>
#include <iomanip>
#include <map>
#include <tuple>
#include <sstream>

#include "s2g/reports/html_report.h"
#include "s2g/reports/image.h"
#include "s2g/reports/render.h"
#include "s2g/reports/sensor_page.h"

namespace s2g::reports {
namespace fs = std::filesystem;
using core::Status;

namespace {
std::string Join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : ", ") + x;
  return out;
}

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream ss;
  ss << std::fixed << std::setprecision(digits) << v;
  return ss.str();
}
std::string Opt(const std::optional<double>& v, int digits, double scale = 1.0) {
  return v ? Fixed(*v * scale, digits) : "–";
}

Status RenderTrial(const eval::TrialOutcome& t, const fs::path& img_dir, const std::string& stem,
                   const ExperimentReportOptions& o, std::vector<GalleryEntry>& gallery) {
  std::vector<core::TriangleMesh> gt, model;
  if (t.scene.support) gt.push_back(t.scene.SupportMesh());
  for (const auto& ob : t.scene.objects) gt.push_back(ob.mesh);
  for (const auto& ob : t.model.world.objects) model.push_back(ob.mesh);
  std::vector<int> keep;
  for (std::size_t i = 0; i < t.scan.cloud.size(); i += static_cast<std::size_t>(std::max(1, o.scan_point_stride)))
    if (t.scan.cloud.valid(i)) keep.push_back(static_cast<int>(i));
  const core::PointCloud pts = t.scan.cloud.Select(keep);
  const RenderScene scene = MakeComparisonScene(gt, model, &pts);
  const Eigen::Vector3d eye = t.scene.sensor.position, target = t.scene.sensor.look_at;
  struct View {
    std::string name, caption;
    Eigen::Vector3d eye;
  };
  std::vector<View> views = {{"sensor", "from the sensor", eye}};
  if (o.side_view) {
    // Rotate the sensor 100 degrees about the vertical through the target: the back sides show.
    const Eigen::Vector3d rel = eye - target;
    const Eigen::Vector3d side = Eigen::AngleAxisd(100.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * rel;
    views.push_back({"side", "from the side (the unseen back)", target + side});
  }
  for (const auto& v : views) {
    const RenderCamera cam = LookAt(v.eye, target, Eigen::Vector3d::UnitZ(), o.image_width, o.image_height, 50.0);
    RenderOptions ro;
    ro.supersample = 2;
    auto img = Render(scene, cam, ro);
    if (!img.ok()) return img.status();
    const std::string file = stem + "_" + v.name + ".png";
    if (Status s = WritePng(img_dir / file, img.value()); !s) return s;
    std::ostringstream cap;
    cap << t.spec.scene << ", " << t.scan.sensor.name << ", seed " << t.spec.seed << ", " << v.caption
        << ": ground truth grey, model in colour, scan points black";
    gallery.push_back({"img/" + file, cap.str()});
  }
  return Status::Ok();
}
}  // namespace

Status WriteExperimentReport(const fs::path& dir, const eval::ExperimentSpec& spec, const eval::ExperimentResult& r,
                             const ExperimentReportOptions& o) {
  std::error_code ec;
  fs::create_directories(dir / "img", ec);
  if (ec) return Status::Fail(dir.string() + ": cannot create: " + ec.message());
  Report rep;
  rep.title = "scan2grasp: experiment " + spec.name;
  std::ostringstream sum;
  int grasp_n = 0, grasp_ok = 0;
  for (const auto& t : r.trials)
    for (const auto& g : t.grasps.outcomes) {
      ++grasp_n;
      grasp_ok += g.trial.success;
    }
  sum << "Run " << r.run_id << ": " << r.trials.size() << " trials (" << spec.scenes.size() << " scenes x "
      << spec.sensors.size() << " sensors x " << spec.seeds.size() << " seeds x " << spec.methods.size() << " methods: " << Join(spec.methods) << "), "
      << Fixed(r.seconds, 1) << " s. Results database: " << r.database.filename().string() << ".\n\n"
      << "Every trial scans the ground-truth scene with the simulated sensor, models the scan, plans " << (r.trials.empty() ? spec.gripper : r.trials.front().grasps.gripper) << " grasps on "
         "the model and executes the best " << spec.grasps_per_object << " per object on the ground truth in Bullet. "
      << "Grasps: " << grasp_ok << " of " << grasp_n << " succeeded.\n\n"
      << "Chamfer distance is the mean of both directions between uniform surface samples (" << spec.metric_samples
      << " per mesh) and the other surface; F-score at 5 mm. A dash means not applicable or not modelled.";
  rep.summary = sum.str();

  ReportTable trials{{"scene", "sensor", "seed", "method", "returns", "objects", "mean Chamfer mm", "mean F@5mm", "segmentation acc.",
                      "support height err mm", "grasps ok/run", "grasp 95% CI", "eps on GT", "contact err mm", "scan s", "model s", "grasp s", "eval s", "status"},
                     {}};
  ReportTable objects{{"scene", "seed", "method", "object", "gt type", "model type", "Chamfer mm", "Hausdorff mm", "F@5mm",
                       "radius err mm", "axis err deg", "profile RMS mm", "box size err mm", "box rot err deg", "visible", "grasp"},
                      {}};
  // Per scene and object: the mean over seeds.
  struct Acc {
    double chamfer = 0, fscore = 0;
    int n = 0, modelled = 0, grasped = 0, tried = 0;
    std::string gt_type;
  };
  std::map<std::tuple<std::string, std::string, std::string>, Acc> acc;  // (scene, object, method)
  for (const auto& t : r.trials) {
    const eval::GraspRunFigures f = eval::SummarizeGrasps(t.grasps);
    const std::string ci = f.ci95_lo ? Fixed(*f.ci95_lo, 2) + "-" + Fixed(*f.ci95_hi, 2) : "–";
    trials.rows.push_back({t.spec.scene, t.scan.sensor.name, std::to_string(t.spec.seed), t.spec.method, std::to_string(t.scan.returns),
                           std::to_string(t.model.world.objects.size()), Opt(t.metrics.mean_chamfer_m, 2, 1000),
                           Opt(t.metrics.mean_fscore, 3), Opt(t.metrics.segmentation_accuracy, 3),
                           Opt(t.metrics.support_height_error_m, 2, 1000),
                           std::to_string(f.successes) + "/" + std::to_string(f.trials), ci, Opt(f.mean_eps_on_gt, 4),
                           Opt(f.mean_contact_error_m, 1, 1000), Fixed(t.seconds_scan, 2),
                           Fixed(t.seconds_model, 2), Fixed(t.seconds_grasp, 2), Fixed(t.seconds_eval, 2),
                           t.status.ok() ? "ok" : t.status.message()});
    for (const auto& m : t.metrics.objects) {
      const modeling::ModeledObject* mo = m.model_label ? t.model.world.FindObject(*m.model_label) : nullptr;
      int tried = 0, succeeded = 0;
      for (const auto& g : t.grasps.outcomes)
        if (g.object_name == m.name) {
          ++tried;
          succeeded += g.trial.success;
        }
      objects.rows.push_back({t.spec.scene, std::to_string(t.spec.seed), t.spec.method, m.name, m.gt_type, m.model_type,
                              m.distances ? Fixed(m.distances->chamfer_m * 1000, 2) : "–",
                              m.distances ? Fixed(m.distances->hausdorff_m * 1000, 1) : "–",
                              m.distances ? Fixed(m.distances->fscore, 3) : "0",
                              m.cylinder ? Fixed(m.cylinder->radius_m * 1000, 2) : "–",
                              m.cylinder ? Fixed(m.cylinder->axis_angle_deg, 2)
                                         : m.profile ? Fixed(m.profile->axis_angle_deg, 2) : "–",
                              m.profile ? Fixed(m.profile->rms_m * 1000, 2) : "–",
                              m.box ? Fixed(m.box->max_abs_size_m * 1000, 2) : "–",
                              m.box ? Fixed(m.box->rotation_deg, 2) : "–", mo ? Fixed(mo->visible_fraction, 2) : "–",
                              tried ? std::to_string(succeeded) + "/" + std::to_string(tried) : "–"});
      Acc& a = acc[{t.spec.scene, m.name, t.spec.method}];
      a.gt_type = m.gt_type;
      ++a.n;
      if (m.distances) {
        ++a.modelled;
        a.chamfer += m.distances->chamfer_m * 1000;
        a.fscore += m.distances->fscore;
      }
      a.tried += tried;
      a.grasped += succeeded;
    }
  }
  ReportTable summary{{"scene", "object", "method", "gt type", "modelled", "mean Chamfer mm", "mean F@5mm", "grasps ok/run"}, {}};
  for (const auto& [key, a] : acc)
    summary.rows.push_back({std::get<0>(key), std::get<1>(key), std::get<2>(key), a.gt_type,
                            std::to_string(a.modelled) + "/" + std::to_string(a.n),
                            a.modelled ? Fixed(a.chamfer / a.modelled, 2) : "–", Fixed(a.fscore / a.n, 3),
                            std::to_string(a.grasped) + "/" + std::to_string(a.tried)});
  rep.tables = {{"Per object, mean over seeds", summary}};
  // Both methods on the same scans, per object side by side.
  if (spec.methods.size() == 2) {
    const std::string& ma = spec.methods[0];
    const std::string& mb = spec.methods[1];
    ReportTable side{{"scene", "object", "gt type", ma + " Chamfer mm", mb + " Chamfer mm", ma + " F@5mm", mb + " F@5mm"}, {}};
    for (const auto& [key, a] : acc) {
      if (std::get<2>(key) != ma) continue;
      const auto other = acc.find({std::get<0>(key), std::get<1>(key), mb});
      if (other == acc.end()) continue;
      const Acc& b = other->second;
      side.rows.push_back({std::get<0>(key), std::get<1>(key), a.gt_type, a.modelled ? Fixed(a.chamfer / a.modelled, 2) : "–",
                           b.modelled ? Fixed(b.chamfer / b.modelled, 2) : "–", Fixed(a.fscore / a.n, 3), Fixed(b.fscore / b.n, 3)});
    }
    rep.tables.push_back({ma + " vs " + mb + ", per object (mean over the same seeds' scans)", side});
  }
  rep.tables.push_back({"Trials", trials});
  rep.tables.push_back({"Objects", objects});
  for (const auto& t : r.trials) {
    const std::string stem = eval::TrialName(t.spec, t.scan.sensor.name);
    if (Status s = RenderTrial(t, dir / "img", stem, o, rep.gallery); !s) return s;
  }
  if (o.sensor_page) {
    SensorPageOptions po;
    po.scene = spec.sensor_page_scene;
    po.image_width = o.image_width;
    po.image_height = o.image_height;
    po.back_link = "index.html";
    auto page = WriteSensorPage(dir, po);
    if (!page.ok()) return page.status();
    rep.links.push_back({kSensorPageFile, "Sensor page: scene " + page.value().scene + " scanned by every sensor preset (" +
                                              std::to_string(page.value().rows.size()) + ")"});
  }
  return WriteHtmlReport(dir / "index.html", rep);
}

}  // namespace s2g::reports
