#include "s2g/reports/sensor_page.h"

#include "s2g/reports/views.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "s2g/reports/html_report.h"
#include "s2g/reports/image.h"
#include "s2g/reports/render.h"
#include "s2g/scenes/scene.h"
#include "s2g/sim/raycaster.h"
#include "s2g/sim/sensor.h"

namespace s2g::reports {
namespace fs = std::filesystem;
using core::Status;

namespace {

constexpr double kPi = 3.14159265358979323846;

// The range-error colour scale: blue (small) through cyan, green and yellow to red (large), a
// hue ramp so that the shading of the points (below) does not read as a different value.
constexpr std::array<std::pair<double, ColourScale::Rgb>, 5> kErrorStops = {{
    {0.00, {40, 80, 200}},
    {0.25, {30, 170, 220}},
    {0.50, {60, 185, 90}},
    {0.75, {240, 200, 40}},
    {1.00, {210, 40, 30}},
}};
/// Returns whose ray meets no surface (spurious returns in empty space).
constexpr ColourScale::Rgb kOffSurfaceRgb = {190, 40, 190};
/// Ground truth under the points: surfaces without a return show in this grey.
constexpr float kGroundTruthGrey = 0.80f;
/// Error ticks of the colour bar, millimetres (those inside the scale are shown).
constexpr std::array<double, 10> kTicksMm = {0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100};

// The common oblique view: the sensor's horizontal direction from the objects turned by this
// azimuth about the vertical, at this elevation, so that shadows, holes and the displacement of
// noisy points along the sensor's rays show from the side.
constexpr double kCommonAzimuthDeg = 50.0;
constexpr double kCommonElevationDeg = 38.0;
/// The ground truth is drawn this fraction of its distance farther from the render camera (see
/// GroundTruthScene): 4 cm at 1 m, several times the axial noise of the Kinect v1 there. Returns
/// farther behind a surface (mixed pixels, veiling points, a wrapped phase) may still hide.
constexpr double kGroundTruthPushBack = 0.04;
/// Point shading, so that objects stand out from the table under a carpet of points: brightness =
/// kShadeAmbient + (1 - kShadeAmbient) max(0, n . l), n the surface normal turned towards the
/// camera, l the direction to a key light fixed to the camera: above, left and behind it (camera
/// frame, y down), as the renderer lights meshes.
constexpr float kShadeAmbient = 0.45f;
Eigen::Vector3f KeyLight_C() { return Eigen::Vector3f(-0.35f, -0.75f, -0.55f).normalized(); }


std::string TickLabel(double mm) {
  std::ostringstream ss;
  ss << mm;
  return ss.str();
}

std::string Slug(std::string s) {
  for (auto& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return s;
}

Eigen::Vector3f ToFloat(const ColourScale::Rgb& c) {
  return Eigen::Vector3f(c[0], c[1], c[2]) / 255.0f;
}

double ScalePosition(double error_mm, double min_mm, double max_mm) {
  if (!(error_mm > min_mm)) return 0.0;
  if (error_mm >= max_mm) return 1.0;
  return std::log(error_mm / min_mm) / std::log(max_mm / min_mm);
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

// ------------------------------------------------------------------------------ range errors
/// Per point of a scan: its range error along its own ray (NaN where there is no return), and
/// whether its ray meets no surface at all.
struct RangeErrors {
  std::vector<float> error_mm;
  std::vector<bool> off_surface;
};

/// The ideal range of a return is where its ray (from the sensor's origin_W through the point)
/// first meets the ground truth: what a noise-free sensor measures along that ray. Comparing along
/// the point's own ray keeps lateral jitter, which moves a return along the surface, out of the
/// error, while mixed pixels, veiling points, wrapped phases and axial noise count in full.
RangeErrors AlongRayErrors(const core::PointCloud& measured, const Eigen::Vector3d& origin_W,
                           const sim::SceneRaycaster& raycaster) {
  constexpr int kPacket = sim::SceneRaycaster::kPacket;
  RangeErrors r;
  const std::size_t n = measured.size();
  r.error_mm.assign(n, std::numeric_limits<float>::quiet_NaN());
  r.off_surface.assign(n, false);
  const Eigen::Vector3f o = origin_W.cast<float>();
  std::array<Eigen::Vector3f, kPacket> dirs;
  std::array<float, kPacket> range;
  std::array<std::size_t, kPacket> index;
  std::array<sim::SceneRaycaster::Hit, kPacket> hits;
  int k = 0;
  const auto flush = [&] {
    raycaster.Cast16(o, dirs.data(), hits.data(), k, /*coherent=*/true);
    for (int j = 0; j < k; ++j) {
      if (hits[j].hit())
        r.error_mm[index[j]] = 1000.0f * std::abs(range[j] - hits[j].t);
      else
        r.off_surface[index[j]] = true;
    }
    k = 0;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!measured.valid(i)) continue;
    const Eigen::Vector3f ray = measured.xyz.col(static_cast<Eigen::Index>(i)) - o;
    range[k] = ray.norm();
    if (!(range[k] > 0.0f)) continue;
    dirs[k] = ray / range[k];
    index[k++] = i;
    if (k == kPacket) flush();
  }
  if (k > 0) flush();
  return r;
}

/// Returns of the ideal scan that the scan lacks (dropouts, holes), as a fraction of the ideal
/// returns; 0 when the scans are not pixel-aligned.
double DroppedFraction(const core::PointCloud& measured, const core::PointCloud& ideal) {
  if (ideal.size() != measured.size()) return 0.0;
  std::size_t ideal_returns = 0, dropped = 0;
  for (std::size_t i = 0; i < ideal.size(); ++i) {
    if (!ideal.valid(i)) continue;
    ++ideal_returns;
    dropped += measured.valid(i) ? 0 : 1;
  }
  return ideal_returns ? static_cast<double>(dropped) / static_cast<double>(ideal_returns) : 0.0;
}

/// Unit surface normals of an organized ideal scan from its grid neighbours (the nearer one of
/// each pair, so that depth edges do not bend them); NaN where there is none.
Eigen::Matrix3Xf GridNormals(const core::PointCloud& ideal) {
  Eigen::Matrix3Xf n = Eigen::Matrix3Xf::Constant(3, static_cast<Eigen::Index>(ideal.size()),
                                                  std::numeric_limits<float>::quiet_NaN());
  if (!ideal.organized()) return n;
  const int w = ideal.width, h = ideal.height;
  const auto at = [&](int i, int j) { return ideal.xyz.col(static_cast<Eigen::Index>(j) * w + i); };
  const auto nearer = [](const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                         const Eigen::Vector3f& b, Eigen::Vector3f& d) {
    const bool va = a.allFinite(), vb = b.allFinite();
    if (!va && !vb) return false;
    if (va && (!vb || (a - p).squaredNorm() <= (b - p).squaredNorm()))
      d = a - p;
    else
      d = p - b;
    return true;
  };
  const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const Eigen::Vector3f p = at(i, j);
      if (!p.allFinite()) continue;
      Eigen::Vector3f du, dv;
      if (!nearer(p, i + 1 < w ? Eigen::Vector3f(at(i + 1, j)) : nan,
                  i > 0 ? Eigen::Vector3f(at(i - 1, j)) : nan, du) ||
          !nearer(p, j + 1 < h ? Eigen::Vector3f(at(i, j + 1)) : nan,
                  j > 0 ? Eigen::Vector3f(at(i, j - 1)) : nan, dv))
        continue;
      const Eigen::Vector3f c = du.cross(dv);
      if (c.norm() > 0.0f) n.col(static_cast<Eigen::Index>(j) * w + i) = c.normalized();
    }
  return n;
}

// ----------------------------------------------------------------------------------- one sensor
struct SensorScans {
  sim::Scan measured, ideal;
  core::Pose X_WS;  ///< where the sensor scanned from
  double scan_ms = 0.0;
};

core::Result<SensorScans> ScanWith(const sim::PresetInfo& preset, const scenes::Scene& scene,
                                   const sim::SceneRaycaster& raycaster, std::uint64_t seed) {
  auto sensor = sim::MakeSensor(preset.name);
  if (!sensor.ok()) return sensor.status();
  SensorScans s;
  s.X_WS = sim::SensorPose(scene.sensor);
  const core::Pose& X_WS = s.X_WS;
  try {
    sim::ScanOptions noisy;
    noisy.seed = seed;
    const auto t0 = std::chrono::steady_clock::now();
    s.measured = sim::ScanScene(scene, raycaster, *sensor.value(), X_WS, noisy);
    s.scan_ms =
        1000.0 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim::ScanOptions ideal = noisy;
    ideal.noise = false;
    s.ideal = sim::ScanScene(scene, raycaster, *sensor.value(), X_WS, ideal);
  } catch (const core::Error& e) {
    return Status::Fail("sensor '" + preset.name + "': " + e.what());
  }
  return s;
}

/// The scan's returns as render points coloured by range error and shaded by the ideal surface's
/// orientation (see kShadeAmbient) for the camera X_WC.
PointsItem ErrorPoints(const core::PointCloud& measured, const RangeErrors& errors,
                       const Eigen::Matrix3Xf& normals, const core::Pose& X_WC,
                       const SensorPageOptions& o) {
  std::vector<Eigen::Index> keep;
  for (std::size_t i = 0; i < measured.size(); ++i)
    if (measured.valid(i)) keep.push_back(static_cast<Eigen::Index>(i));
  PointsItem item;
  item.p_W.resize(3, static_cast<Eigen::Index>(keep.size()));
  item.rgb.resize(3, static_cast<Eigen::Index>(keep.size()));
  item.point_size_px = o.point_size_px;
  const Eigen::Vector3f eye = X_WC.translation().cast<float>();
  const Eigen::Vector3f light_W = X_WC.linear().cast<float>() * KeyLight_C();
  for (std::size_t k = 0; k < keep.size(); ++k) {
    const Eigen::Index i = keep[k];
    const Eigen::Vector3f p = measured.xyz.col(i);
    const auto c = static_cast<Eigen::Index>(k);
    item.p_W.col(c) = p;
    const std::size_t u = static_cast<std::size_t>(i);
    const Eigen::Vector3f base =
        errors.off_surface[u]
            ? ToFloat(kOffSurfaceRgb)
            : RangeErrorColour(errors.error_mm[u], o.error_min_mm, o.error_max_mm);
    float shade = 0.5f * (1.0f + kShadeAmbient);
    Eigen::Vector3f n = normals.col(i);
    if (n.allFinite()) {
      if (n.dot(eye - p) < 0.0f) n = -n;
      shade = kShadeAmbient + (1.0f - kShadeAmbient) * std::max(0.0f, n.dot(light_W));
    }
    item.rgb.col(c) = (shade * base).cwiseMin(1.0f).cwiseMax(0.0f);
  }
  return item;
}

/// The ground truth in grey, scaled about `eye` by 1 + kGroundTruthPushBack: every vertex moves
/// back along its own line of sight, so the image of the surfaces is unchanged while returns that
/// noise put a little behind a surface stay in front of it and visible.
RenderScene GroundTruthScene(const scenes::Scene& scene, const Eigen::Vector3d& eye) {
  RenderScene rs;
  const Eigen::Vector4f grey(kGroundTruthGrey, kGroundTruthGrey, kGroundTruthGrey, 1.0f);
  const auto pushed = [&](core::TriangleMesh mesh) {
    mesh.vertices =
        ((1.0 + kGroundTruthPushBack) * (mesh.vertices.colwise() - eye)).colwise() + eye;
    return mesh;
  };
  if (scene.support) rs.meshes.push_back({pushed(scene.SupportMesh()), grey});
  for (const auto& ob : scene.objects) rs.meshes.push_back({pushed(ob.mesh), grey});
  return rs;
}

/// A view of every sensor's scan: its camera and the ground truth drawn behind the points.
struct View {
  std::string name;  ///< file-name suffix
  RenderCamera camera;
  RenderScene ground_truth;
};

Status RenderView(const View& view, PointsItem points, const fs::path& file) {
  RenderScene rs = view.ground_truth;
  rs.points.push_back(std::move(points));
  RenderOptions ro;
  ro.supersample = 2;
  auto img = Render(rs, view.camera, ro);
  if (!img.ok()) return img.status();
  return WritePng(file, img.value());
}

/// Scans with one preset, renders its two views into `img_dir` and fills its row.
Status AddSensor(const sim::PresetInfo& preset, const scenes::Scene& scene,
                 const sim::SceneRaycaster& raycaster, const View& common, const View& from_sensor,
                 const fs::path& img_dir, const SensorPageOptions& o, SensorPageRow& row) {
  row.sensor = preset.name;
  row.kind = preset.kind;
  row.summary = preset.summary;
  auto scans = ScanWith(preset, scene, raycaster, o.seed);
  if (!scans.ok()) {
    row.status = scans.status();
    return Status::Ok();
  }
  const sim::Scan& m = scans.value().measured;
  row.width = m.cloud.width;
  row.height = m.cloud.height;
  row.returns = m.returns;
  row.return_fraction =
      m.cloud.size() ? static_cast<double>(m.returns) / static_cast<double>(m.cloud.size()) : 0.0;
  row.scan_ms = scans.value().scan_ms;
  const RangeErrors errors = AlongRayErrors(m.cloud, scans.value().X_WS.translation(), raycaster);
  row.dropped_fraction = DroppedFraction(m.cloud, scans.value().ideal.cloud);
  std::vector<double> finite;
  for (std::size_t i = 0; i < errors.error_mm.size(); ++i) {
    if (std::isfinite(errors.error_mm[i])) finite.push_back(errors.error_mm[i]);
    row.off_surface_returns += errors.off_surface[i] ? 1 : 0;
  }
  if (!finite.empty()) row.median_error_mm = Median(std::move(finite));
  const Eigen::Matrix3Xf normals =
      scans.value().ideal.cloud.size() == m.cloud.size()
          ? GridNormals(scans.value().ideal.cloud)
          : Eigen::Matrix3Xf::Constant(3, static_cast<Eigen::Index>(m.cloud.size()),
                                       std::numeric_limits<float>::quiet_NaN());
  const std::string stem = "sensors_" + Slug(preset.name);
  for (const View* view : {&common, &from_sensor}) {
    const std::string file = stem + "_" + view->name + ".png";
    PointsItem points = ErrorPoints(m.cloud, errors, normals, view->camera.X_WC, o);
    if (Status s = RenderView(*view, std::move(points), img_dir / file); !s) return s;
    (view == &common ? row.common_image : row.sensor_image) = "img/" + file;
  }
  return Status::Ok();
}

// ------------------------------------------------------------------------------------------ page
ColourScale ErrorScale(const SensorPageOptions& o) {
  ColourScale scale;
  scale.title =
      "Colour: range error |measured − ideal| along the sensor's ray, mm (log scale); shading "
      "only shows the surface's orientation";
  for (const auto& [position, rgb] : kErrorStops) scale.stops.emplace_back(position, rgb);
  for (const double mm : kTicksMm)
    if (mm >= o.error_min_mm * (1 - 1e-9) && mm <= o.error_max_mm * (1 + 1e-9))
      scale.ticks.emplace_back(ScalePosition(mm, o.error_min_mm, o.error_max_mm), TickLabel(mm));
  scale.swatches.push_back({kOffSurfaceRgb, "return on a ray that meets no surface"});
  const auto g = static_cast<std::uint8_t>(std::lround(255 * kGroundTruthGrey * 0.9));
  scale.swatches.push_back({{g, g, g}, "ground truth (grey where no return)"});
  return scale;
}

Report PageReport(const SensorPage& page, const scenes::Scene& scene, const SensorPageOptions& o) {
  Report rep;
  rep.title = "scan2grasp: one scene, every sensor";
  if (!o.back_link.empty()) rep.links.push_back({o.back_link, "← experiment report"});
  std::ostringstream sum;
  const Eigen::Vector3d& p = scene.sensor.position;
  const Eigen::Vector3d& t = scene.sensor.look_at;
  sum << "Scene " << scene.name << " (" << o.scene << ") scanned by every sensor preset ("
      << page.rows.size() << "), each as shipped, from the scene's sensor pose (at ["
      << Fixed(p.x(), 2) << ", " << Fixed(p.y(), 2) << ", " << Fixed(p.z(), 2) << "] m looking at ["
      << Fixed(t.x(), 2) << ", " << Fixed(t.y(), 2) << ", " << Fixed(t.z(), 2)
      << "] m), noise seed " << o.seed << ".\n\n"
      << "Every return is coloured by its range error: the distance from the sensor's origin to "
         "the point "
         "minus the distance at which the same ray meets the ground truth, which is what a "
         "noise-free sensor "
         "measures along it. Axial noise, quantisation, bias, mixed pixels, veiling points and "
         "wrapped phases "
         "count in full; lateral jitter, which moves a return along the surface, does not. Each "
         "sensor's pair "
         "of images: first from one common oblique camera, the same for every sensor, framed on "
         "the objects; "
         "then from the sensor's own pose, its image cropped to the same objects. Grey ground "
         "truth shows where a sensor returned nothing: shadows, holes, "
         "dropouts, outside its field of view or range.\n\n"
      << "The table: scan size (columns x rows); returns, and the fraction of the scan's cells "
         "with one; "
         "dropped: returns that the same sensor's ideal scan (no noise, quantisation, bias, "
         "dropouts, mixed "
         "pixels or artifacts; the same sampling pattern, range limits and shadows) has but this "
         "scan lacks; "
         "the median range error; off-surface: returns on rays that meet no surface. The "
         "scans' wall times are apart, on the report's timings page.";
  for (const SensorPageRow& r : page.rows)
    if (!r.status.ok())
      sum << "\n\nPreset " << r.sensor << " could not be scanned: " << r.status.message();
  rep.summary = sum.str();
  ReportTable table{{"sensor", "kind", "resolution", "returns", "with return", "dropped",
                     "median |error| mm", "off-surface"},
                    {}};
  for (const SensorPageRow& r : page.rows) {
    if (!r.status.ok()) {
      table.rows.push_back({r.sensor, r.kind, "failed", "–", "–", "–", "–", "–"});
      continue;
    }
    table.rows.push_back({r.sensor, r.kind,
                          std::to_string(r.width) + " x " + std::to_string(r.height),
                          std::to_string(r.returns), Fixed(100.0 * r.return_fraction, 1) + "%",
                          Fixed(100.0 * r.dropped_fraction, 1) + "%",
                          r.median_error_mm ? Fixed(*r.median_error_mm, 2) : "–",
                          std::to_string(r.off_surface_returns)});
  }
  rep.tables.push_back({"Sensors", table});
  rep.gallery_heading = "Scans";
  rep.gallery_columns = 2;
  rep.colour_scales.push_back(ErrorScale(o));
  for (const SensorPageRow& r : page.rows) {
    if (r.common_image.empty()) continue;
    const std::string head = r.sensor + " (" + r.kind + ", " + std::to_string(r.width) + " x " +
                             std::to_string(r.height) + ", median |error| " +
                             (r.median_error_mm ? Fixed(*r.median_error_mm, 2) + " mm" : "–") + ")";
    rep.gallery.push_back({r.common_image, head + ": common oblique view. " + r.summary});
    rep.gallery.push_back({r.sensor_image, head + ": from the sensor"});
  }
  return rep;
}

}  // namespace

Status SensorPageOptions::Validate() const {
  if (image_width <= 0 || image_height <= 0)
    return Status::Fail("SensorPageOptions: image size " + std::to_string(image_width) + "x" +
                        std::to_string(image_height) + " must be positive");
  if (!(point_size_px > 0.0f))
    return Status::Fail("SensorPageOptions: point_size_px must be positive");
  if (!(error_min_mm > 0.0 && error_max_mm > error_min_mm && std::isfinite(error_max_mm)))
    return Status::Fail(
        "SensorPageOptions: need 0 < error_min_mm < error_max_mm, got error_min_mm=" +
        Fixed(error_min_mm, 3) + ", error_max_mm=" + Fixed(error_max_mm, 3));
  return Status::Ok();
}

Eigen::Vector3f RangeErrorColour(double error_mm, double min_mm, double max_mm) {
  const double x = ScalePosition(error_mm, min_mm, max_mm);
  for (std::size_t k = 1; k < kErrorStops.size(); ++k) {
    const auto& [x1, c1] = kErrorStops[k];
    if (x > x1 && k + 1 < kErrorStops.size()) continue;
    const auto& [x0, c0] = kErrorStops[k - 1];
    const float a = static_cast<float>(std::clamp((x - x0) / (x1 - x0), 0.0, 1.0));
    return (1.0f - a) * ToFloat(c0) + a * ToFloat(c1);
  }
  return ToFloat(kErrorStops.back().second);
}

core::Result<SensorPage> WriteSensorPage(const fs::path& dir, const SensorPageOptions& o) {
  if (Status s = o.Validate(); !s) return s;
  const auto t0 = std::chrono::steady_clock::now();
  auto spec = scenes::LoadSceneSpec(o.scene);
  if (!spec.ok()) return Status::Fail("sensor page: " + spec.status().message());
  auto compiled = scenes::CompileScene(spec.value());
  if (!compiled.ok()) return Status::Fail("sensor page: " + compiled.status().message());
  const scenes::Scene& scene = compiled.value();
  std::error_code ec;
  fs::create_directories(dir / "img", ec);
  if (ec) return Status::Fail(dir.string() + ": cannot create: " + ec.message());

  const sim::SceneRaycaster raycaster(scene);
  View common{"common", ObliqueCamera(scene, o.image_width, o.image_height, kCommonAzimuthDeg, kCommonElevationDeg), {}};
  View from_sensor{"sensor", SensorCamera(scene, o.image_width, o.image_height), {}};
  for (View* view : {&common, &from_sensor})
    view->ground_truth = GroundTruthScene(scene, view->camera.X_WC.translation());
  SensorPage page;
  page.scene = scene.name;
  for (const sim::PresetInfo& preset : sim::SensorPresets()) {
    SensorPageRow& row = page.rows.emplace_back();
    if (Status s = AddSensor(preset, scene, raycaster, common, from_sensor, dir / "img", o, row);
        !s)
      return s;
  }
  page.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (Status s = WriteHtmlReport(dir / kSensorPageFile, PageReport(page, scene, o)); !s) return s;
  return page;
}

}  // namespace s2g::reports
