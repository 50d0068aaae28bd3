// s2g supervise SCAN --serve: the supervisor's web view (web_view.h). The page (web_view_page.cc)
// shows the scan; a person clicks seeds and runs operations, which the server appends to its seed
// file and models with the same code as `s2g model --seeds`.
#include "web_view.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "http_server.h"
#include "s2g/core/io.h"
#include "s2g/modeling/supervised.h"

namespace s2g::cli {

extern const char* const kWebViewPage;

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::size_t kMaxPagePoints = 300000;
constexpr const char* kThreeDir = "/usr/share/javascript/three";  // Debian's libjs-three
const char* const kScripts[][2] = {{"/three.min.js", "/build/three.min.js"},
                                   {"/OrbitControls.js", "/examples/js/controls/OrbitControls.js"}};

// Every stride-th finite point as float32 x, y, z, view (the view index, 0 for single-view scans).
std::string PagePoints(const core::PointCloud& cloud, std::size_t& sent) {
  std::vector<std::size_t> finite;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.valid(i)) finite.push_back(i);
  const std::size_t stride = (finite.size() + kMaxPagePoints - 1) / kMaxPagePoints;
  std::vector<float> out;
  for (std::size_t k = 0; k < finite.size(); k += std::max<std::size_t>(stride, 1)) {
    const auto i = finite[k];
    const auto p = cloud.xyz.col(static_cast<Eigen::Index>(i));
    out.insert(out.end(),
               {p.x(), p.y(), p.z(),
                cloud.view.size() == cloud.size() ? static_cast<float>(cloud.view[i]) : 0.f});
  }
  sent = out.size() / 4;
  return std::string(reinterpret_cast<const char*>(out.data()), out.size() * sizeof(float));
}

Eigen::Vector3d Point(const json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3 ||
      !std::all_of(j.begin(), j.end(), [](const json& v) { return v.is_number(); }))
    throw Failure(what + ": expected [x, y, z], got " + j.dump());
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// The page's operation as a seed-file operation. Only the shape is checked here; ParseSeedFile
// checks the rest, as for a seed file on disk.
modeling::SeedOp OpFromJson(const json& j) {
  if (!j.is_object()) throw Failure("expected a JSON object");
  modeling::SeedOp op;
  const std::string name = j.value("op", "");
  bool known = false;
  for (int k = 0; k <= static_cast<int>(modeling::SeedOpKind::kBoxFromPlanes); ++k)
    if (modeling::SeedOpName(static_cast<modeling::SeedOpKind>(k)) == name)
      op.kind = static_cast<modeling::SeedOpKind>(k), known = true;
  if (!known) throw Failure("unknown operation '" + name + "'");
  op.id = j.value("id", "");
  if (op.id.empty() || !std::all_of(op.id.begin(), op.id.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '+';
      }))
    throw Failure("the id must be a non-empty word of letters, digits, _, - and +, got '" + op.id +
                  "'");
  for (const auto& s : j.value("seeds", json::array())) op.seeds.push_back(Point(s, "seed"));
  for (const auto& r : j.value("refs", json::array()))
    op.refs.push_back(r.is_string() ? r.get<std::string>() : r.dump());
  const std::size_t refs_needed[] = {0, 0, 0, 2, 3, 2, 3};
  const auto need = refs_needed[static_cast<int>(op.kind)];
  if (op.refs.size() != need && op.kind != modeling::SeedOpKind::kRandomSurface)
    throw Failure(name + " needs " + std::to_string(need) + " ids, got " +
                  std::to_string(op.refs.size()));
  if (op.kind == modeling::SeedOpKind::kRandomSurface) {
    // Its region: the box of the clicked points grown by 5 cm; viewed along a plane's normal or
    // `normal`.
    if (op.seeds.size() < 2)
      throw Failure("random_surface: click at least two points to span its region");
    for (const auto& s : op.seeds) op.region.extend(s);
    op.region.min().array() -= 0.05, op.region.max().array() += 0.05;
    op.seeds.clear();
    if (op.refs.empty()) op.view_normal = Point(j.value("normal", json()), "random_surface normal");
    if (op.refs.size() > 1) throw Failure("random_surface takes at most one plane id");
  }
  return op;
}

json MeshJson(const core::TriangleMesh& mesh) {
  json v = json::array(), f = json::array();
  for (Eigen::Index c = 0; c < mesh.vertices.cols(); ++c)
    for (int r = 0; r < 3; ++r) v.push_back(std::round(mesh.vertices(r, c) * 1e5) / 1e5);
  for (Eigen::Index c = 0; c < mesh.faces.cols(); ++c)
    for (int r = 0; r < 3; ++r) f.push_back(mesh.faces(r, c));
  return {{"vertices", v}, {"faces", f}};
}

json StepJson(const modeling::SupervisedStep& st) {
  return {{"id", st.id},
          {"op", st.op},
          {"ok", st.status.ok()},
          {"message", st.status.ok() ? "" : st.status.message()},
          {"summary", st.summary},
          {"points", st.points},
          {"rms_mm", st.rms_m * 1e3}};
}

class WebView {
 public:
  WebView(const std::string& scan, const std::string& out)
      : scan_(scan), out_(out), cloud_(Take(core::ReadPcd(scan))) {
    for (const auto& s : kScripts)
      if (!fs::exists(std::string(kThreeDir) + s[1]))
        throw Failure(
            std::string(kThreeDir) + s[1] +
            " is missing: the web view needs Debian's libjs-three (scripts/install-deps.sh)");
    points_ = PagePoints(cloud_, points_sent_);
    if (points_sent_ == 0) throw Failure(scan + ": no finite points to show");
    seeds_.source = out_;
  }

  HttpResponse Handle(const HttpRequest& r) {
    try {
      if (r.path == "/" && r.method == "GET")
        return {200, "text/html; charset=utf-8", kWebViewPage};
      for (const auto& s : kScripts)
        if (r.path == s[0])
          return {200, "text/javascript", Take(core::ReadTextFile(std::string(kThreeDir) + s[1]))};
      if (r.path == "/points.bin") return {200, "application/octet-stream", points_};
      if (r.path == "/info.json") return Json(Info());
      if (r.path == "/quit")
        return quit_ = true, HttpResponse{200, "text/plain; charset=utf-8", "bye\n"};
      if (r.method != "POST")
        return {404, "text/plain; charset=utf-8", "not found: " + r.path + "\n"};
      if (r.path == "/op") return Json(Run(json::parse(r.body)));
      if (r.path == "/save") {
        Check(modeling::WriteSeedFile(out_, seeds_));
        std::cout << "saved " << seeds_.ops.size() << " operations -> " << out_ << std::endl;
        return Json({{"ok", true},
                     {"path", fs::absolute(out_).string()},
                     {"operations", seeds_.ops.size()}});
      }
      return {404, "text/plain; charset=utf-8", "not found: " + r.path + "\n"};
    } catch (const json::exception& e) {
      return Json({{"ok", false}, {"message", std::string("bad request: ") + e.what()}});
    } catch (const Failure& e) {
      return Json({{"ok", false}, {"message", e.what()}});
    }
  }
  bool quit() const { return quit_; }

 private:
  static HttpResponse Json(const json& j) { return {200, "application/json", j.dump()}; }

  json Info() const {
    const Eigen::Vector3d eye = cloud_.X_WS.translation();
    return {{"scan", scan_},
            {"points", cloud_.size()},
            {"points_sent", points_sent_},
            {"viewpoint", {eye.x(), eye.y(), eye.z()}},
            {"views", !cloud_.view.empty()},
            {"out", fs::absolute(out_).string()}};
  }

  // Appends the operation, models the whole seed file so far and keeps the operation if it worked.
  json Run(const json& request) {
    modeling::SeedFile candidate = seeds_;
    candidate.ops.push_back(OpFromJson(request));
    auto parsed = modeling::ParseSeedFile(modeling::SeedFileYaml(candidate), out_);
    if (!parsed.ok()) return {{"ok", false}, {"message", parsed.status().message()}};
    const auto result =
        modeling::ModelSupervised(cloud_, parsed.value(), modeling::SupervisedOptions());
    const auto& step = result.steps.back();
    std::cout << "  " << step.op << " '" << step.id
              << "': " << (step.status.ok() ? step.summary : "failed: " + step.status.message())
              << std::endl;
    if (!step.status.ok())
      return {{"ok", false}, {"message", step.status.message()}, {"step", StepJson(step)}};
    seeds_ = std::move(parsed).value();
    json steps = json::array(), objects = json::array();
    for (const auto& st : result.steps) steps.push_back(StepJson(st));
    for (const auto& obj : result.world.objects)
      objects.push_back({{"id", obj.id},
                         {"type", modeling::ObjectType(obj.params)},
                         {"mesh", MeshJson(obj.mesh)}});
    return {{"ok", true}, {"step", StepJson(step)}, {"steps", steps}, {"objects", objects}};
  }

  std::string scan_, out_;
  core::PointCloud cloud_;
  std::string points_;
  std::size_t points_sent_ = 0;
  modeling::SeedFile seeds_;
  bool quit_ = false;
};

}  // namespace

void ServeSupervisor(const std::string& scan, int port, std::string out) {
  if (out.empty()) out = (fs::path(scan).parent_path() / "seeds.yaml").string();
  WebView view(scan, out);
  ServeHttp(
      port,
      [&](int bound) {
        std::cout << "supervise " << scan << ": serving the web view at http://127.0.0.1:" << bound
                  << "/ (seed file " << out << "; Ctrl-C or /quit to stop)" << std::endl;
      },
      [&](const HttpRequest& r) { return view.Handle(r); }, [&] { return view.quit(); });
  std::cout << "supervise: stopped" << std::endl;
}

}  // namespace s2g::cli
