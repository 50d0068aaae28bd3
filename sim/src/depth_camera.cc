#include "s2g/sim/depth_camera.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "s2g/core/io.h"

namespace s2g::sim {
using core::Status;

Status DepthCameraModel::Validate() const {
  if (width <= 0 || height <= 0) return Status::Fail("sensor " + name + ": image size must be positive");
  if (fx <= 0 || fy <= 0) return Status::Fail("sensor " + name + ": focal lengths must be positive");
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m)) return Status::Fail("sensor " + name + ": need 0 < min_depth < max_depth");
  if (axial_a_m < 0 || axial_b_per_m < 0 || lateral_sigma_px < 0) return Status::Fail("sensor " + name + ": noise parameters must not be negative");
  return Status::Ok();
}

DepthCameraModel KinectV1() { return DepthCameraModel{}; }

std::vector<std::string> SensorNames() { return {"kinect_v1"}; }

core::Result<DepthCameraModel> SensorByName(const std::string& name) {
  if (name == "kinect_v1") return KinectV1();
  std::string list;
  for (const auto& n : SensorNames()) list += " " + n;
  return Status::Fail("unknown sensor '" + name + "' (known:" + list + ")");
}

core::Pose SensorPose(const scenes::SensorSpec& sensor) {
  const Eigen::Vector3d dir = (sensor.look_at - sensor.position).normalized();
  const Eigen::Vector3d up = std::abs(dir.z()) > 0.999 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  return core::LookAt(sensor.position, sensor.look_at, up);
}

// ------------------------------------------------------------------------------------ raycaster
struct SceneRaycaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<std::uint32_t> labels;  // geomID -> label

  void Add(const core::TriangleMesh& mesh, std::uint32_t label) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.num_vertices()));
    for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.vertices(k, i));
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), mesh.num_faces()));
    for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f)
      for (int k = 0; k < 3; ++k) idx[3 * f + k] = static_cast<unsigned>(mesh.faces(k, f));
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    if (labels.size() <= id) labels.resize(id + 1, core::kLabelNone);
    labels[id] = label;
  }
};

SceneRaycaster::SceneRaycaster(const scenes::Scene& s) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw core::Error("Embree: rtcNewDevice failed (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  if (s.support) impl_->Add(s.SupportMesh(), core::kLabelSupport);
  for (const auto& o : s.objects) impl_->Add(o.mesh, o.label);
  rtcCommitScene(impl_->scene);
}

SceneRaycaster::~SceneRaycaster() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

SceneRaycaster::Hit SceneRaycaster::Cast(const Eigen::Vector3f& o, const Eigen::Vector3f& d) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = o.x(); rh.ray.org_y = o.y(); rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x(); rh.ray.dir_y = d.y(); rh.ray.dir_z = d.z();
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = ~0u;
  rh.ray.flags = 0;
  rh.ray.time = 0.0f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
  return {rh.ray.tfar, impl_->labels[rh.hit.geomID]};
}

void SceneRaycaster::Cast16(const Eigen::Vector3f& o, const Eigen::Vector3f* dirs, Hit* hits) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int i = 0; i < 16; ++i) {
    valid[i] = -1;
    rh.ray.org_x[i] = o.x(); rh.ray.org_y[i] = o.y(); rh.ray.org_z[i] = o.z();
    rh.ray.dir_x[i] = dirs[i].x(); rh.ray.dir_y[i] = dirs[i].y(); rh.ray.dir_z[i] = dirs[i].z();
    rh.ray.tnear[i] = 0.0f;
    rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
    rh.ray.mask[i] = ~0u;
    rh.ray.flags[i] = 0;
    rh.ray.time[i] = 0.0f;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(valid, impl_->scene, &ctx, &rh);
  for (int i = 0; i < 16; ++i) {
    if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) hits[i] = {};
    else hits[i] = {rh.ray.tfar[i], impl_->labels[rh.hit.geomID[i]]};
  }
}

// ------------------------------------------------------------------------------------------ scan
Scan ScanScene(const scenes::Scene& scene, const SceneRaycaster& raycaster, const DepthCameraModel& sensor,
               const core::Pose& X_WS, const ScanOptions& options) {
  if (Status s = sensor.Validate(); !s) throw core::Error(s.message());
  Scan scan;
  scan.sensor = sensor;
  scan.options = options;
  scan.scene_name = scene.name;
  scan.scene_source = scene.source;
  if (scene.support) scan.label_names.emplace_back(core::kLabelSupport, "support");
  for (const auto& o : scene.objects) scan.label_names.emplace_back(o.label, o.name);

  const int W = sensor.width, H = sensor.height;
  core::PointCloud& c = scan.cloud;
  c.width = W;
  c.height = H;
  c.X_WS = X_WS;
  c.xyz.setConstant(3, static_cast<Eigen::Index>(W) * H, std::numeric_limits<float>::quiet_NaN());
  c.label.assign(static_cast<std::size_t>(W) * H, core::kLabelNone);
  const Eigen::Matrix3f R = X_WS.linear().cast<float>();
  const Eigen::Vector3f origin = X_WS.translation().cast<float>();
  constexpr int kPacket = 16;

  tbb::parallel_for(0, H, [&](int v) {
    Eigen::Vector3f dirs_S[kPacket], dirs_W[kPacket];
    SceneRaycaster::Hit hits[kPacket];
    double noise[kPacket];
    for (int u0 = 0; u0 < W; u0 += kPacket) {
      const int n = std::min(kPacket, W - u0);
      for (int k = 0; k < kPacket; ++k) {
        const int u = u0 + std::min(k, n - 1);
        const std::uint64_t pixel = static_cast<std::uint64_t>(v) * static_cast<std::uint64_t>(W) + static_cast<std::uint64_t>(u);
        double du = 0.0, dv = 0.0;
        noise[k] = 0.0;
        if (options.noise) {
          core::Rng rng(options.seed, pixel);
          du = sensor.lateral_sigma_px * rng.Normal();
          dv = sensor.lateral_sigma_px * rng.Normal();
          noise[k] = rng.Normal();
        }
        dirs_S[k] = Eigen::Vector3f(static_cast<float>((u + du - sensor.cx) / sensor.fx),
                                    static_cast<float>((v + dv - sensor.cy) / sensor.fy), 1.0f)
                        .normalized();
        dirs_W[k] = R * dirs_S[k];
      }
      raycaster.Cast16(origin, dirs_W, hits);
      for (int k = 0; k < n; ++k) {
        if (!std::isfinite(hits[k].t)) continue;
        const double z = hits[k].t * dirs_S[k].z();
        if (z < sensor.min_depth_m || z > sensor.max_depth_m) continue;
        const double t = hits[k].t + noise[k] * sensor.AxialSigma(z) / dirs_S[k].z();
        const auto idx = static_cast<Eigen::Index>(v) * W + u0 + k;
        c.xyz.col(idx) = origin + static_cast<float>(t) * dirs_W[k];
        c.label[static_cast<std::size_t>(idx)] = hits[k].label;
      }
    }
  });
  for (std::size_t i = 0; i < c.size(); ++i) scan.returns += c.valid(i) ? 1 : 0;
  return scan;
}

Status WriteScan(const std::filesystem::path& pcd_path, const Scan& scan) {
  using nlohmann::json;
  const auto& s = scan.sensor;
  const Eigen::Quaterniond q(scan.cloud.X_WS.linear());
  json labels = json::object();
  labels["0"] = "none";
  for (const auto& [label, name] : scan.label_names) labels[std::to_string(label)] = name;
  const Eigen::Vector3d p = scan.cloud.X_WS.translation();
  json j = {
      {"format", "s2g-scan/1"},
      {"pcd", pcd_path.filename().string()},
      {"frame", "world, metres"},
      {"scene", {{"name", scan.scene_name}, {"source", scan.scene_source}}},
      {"seed", scan.options.seed},
      {"noise", scan.options.noise},
      {"sensor",
       {{"model", s.name}, {"type", "pinhole_depth_camera"}, {"width", s.width}, {"height", s.height},
        {"fx", s.fx}, {"fy", s.fy}, {"cx", s.cx}, {"cy", s.cy}, {"min_depth_m", s.min_depth_m},
        {"max_depth_m", s.max_depth_m},
        {"axial_noise", {{"model", "sigma_z = a + b (z - z0)^2"}, {"a_m", s.axial_a_m}, {"b_per_m", s.axial_b_per_m}, {"z0_m", s.axial_z0_m}}},
        {"lateral_sigma_px", s.lateral_sigma_px}}},
      {"X_WS", {{"position", {p.x(), p.y(), p.z()}}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}}},
      {"returns", scan.returns},
      {"labels", labels}};
  std::filesystem::path json_path = pcd_path;
  json_path.replace_extension(".json");
  return core::WriteAtomically(pcd_path, [&](const std::filesystem::path& tmp) {
    if (Status st = core::WritePcd(tmp, scan.cloud); !st) return st;
    return core::WriteTextFile(json_path, j.dump(2) + "\n");
  });
}

}  // namespace s2g::sim
