#include "s2g/modeling/world_model.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <system_error>
#include <unistd.h>

#include "s2g/core/io.h"
#include "s2g/core/mesh.h"
#include "s2g/modeling/export.h"

namespace s2g::modeling {
namespace fs = std::filesystem;
using core::Status;
using nlohmann::json;

std::string ModeledObject::type() const { return ObjectType(params); }

std::string ObjectType(const ObjectParams& params) {
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, core::Box>) return "box";
        if constexpr (std::is_same_v<T, core::Cylinder>) return "cylinder";
        if constexpr (std::is_same_v<T, core::Sphere>) return "sphere";
        if constexpr (std::is_same_v<T, core::Rotational>) return "rotational";
        if constexpr (std::is_same_v<T, BoundedPlane>) return "plane";
        if constexpr (std::is_same_v<T, Freeform>) return "freeform";
      },
      params);
}

const ModeledObject* WorldModel::FindObject(std::uint32_t label) const {
  for (const auto& o : objects)
    if (o.label == label) return &o;
  return nullptr;
}

core::TriangleMesh PlaneMesh(const BoundedPlane& bp) {
  core::TriangleMesh m;
  const auto n = static_cast<Eigen::Index>(bp.boundary.size());
  if (n < 3) return m;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : bp.boundary) c += p;
  c /= static_cast<double>(n);
  m.vertices.resize(3, n + 1);
  m.vertices.col(0) = c;
  for (Eigen::Index i = 0; i < n; ++i) m.vertices.col(i + 1) = bp.boundary[static_cast<std::size_t>(i)];
  m.faces.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i) m.faces.col(i) << 0, static_cast<int>(i + 1), static_cast<int>((i + 1) % n + 1);
  // Face along the plane normal.
  const Eigen::Vector3d fn = (m.vertices.col(1) - c).cross(m.vertices.col(2) - c);
  if (fn.dot(bp.plane.normal) < 0) m.faces.row(1).swap(m.faces.row(2));
  return m;
}

core::TriangleMesh WorldModel::SceneMesh() const {
  core::TriangleMesh all;
  for (const auto& s : support_planes) all.Append(PlaneMesh(s.plane));
  for (const auto& o : objects) all.Append(o.mesh);
  return all;
}

namespace {
json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json Mat(const Eigen::Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}
json Boundary(const std::vector<Eigen::Vector3d>& b) {
  json a = json::array();
  for (const auto& p : b) a.push_back(Vec(p));
  return a;
}
json Params(const ObjectParams& params) {
  return std::visit(
      [](const auto& v) -> json {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, core::Box>) {
          return {{"center", Vec(v.center)}, {"size", Vec(v.size)}, {"rotation", Mat(v.rotation)}};
        } else if constexpr (std::is_same_v<T, core::Cylinder>) {
          return {{"center", Vec(v.center)}, {"axis", Vec(v.axis)}, {"radius", v.radius}, {"height", v.height}};
        } else if constexpr (std::is_same_v<T, core::Sphere>) {
          return {{"center", Vec(v.center)}, {"radius", v.radius}};
        } else if constexpr (std::is_same_v<T, core::Rotational>) {
          json prof = json::array();
          for (const auto& rh : v.profile) prof.push_back(json::array({rh.x(), rh.y()}));
          return {{"base", Vec(v.base)}, {"axis", Vec(v.axis)}, {"profile", prof}};
        } else if constexpr (std::is_same_v<T, Freeform>) {
          return json::object();
        } else {
          return {{"normal", Vec(v.plane.normal)}, {"d", v.plane.d}, {"boundary", Boundary(v.boundary)}};
        }
      },
      params);
}

// Reading: each accessor throws a message naming the field.
struct FieldError {
  std::string message;
};
const json& At(const json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw FieldError{where + ": missing '" + key + "'"};
  return j.at(key);
}
double Num(const json& j, const std::string& key, const std::string& where) {
  const json& v = At(j, key, where);
  if (!v.is_number()) throw FieldError{where + "." + key + ": expected a number"};
  return v.get<double>();
}
Eigen::Vector3d V3(const json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    throw FieldError{where + ": expected [x, y, z]"};
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}
Eigen::Vector3d V3(const json& j, const std::string& key, const std::string& where) {
  return V3(At(j, key, where), where + "." + key);
}
std::vector<Eigen::Vector3d> Poly(const json& j, const std::string& where) {
  std::vector<Eigen::Vector3d> out;
  if (!j.is_array()) throw FieldError{where + ": expected a list of points"};
  for (std::size_t i = 0; i < j.size(); ++i) out.push_back(V3(j[i], where + "[" + std::to_string(i) + "]"));
  return out;
}
ObjectParams ParseParams(const std::string& type, const json& p, const std::string& where) {
  if (type == "box") {
    core::Box b;
    b.center = V3(p, "center", where);
    b.size = V3(p, "size", where);
    const json& r = At(p, "rotation", where);
    if (!r.is_array() || r.size() != 3) throw FieldError{where + ".rotation: expected 3 rows"};
    for (int i = 0; i < 3; ++i) b.rotation.row(i) = V3(r[static_cast<std::size_t>(i)], where + ".rotation").transpose();
    return b;
  }
  if (type == "cylinder") {
    core::Cylinder c;
    c.center = V3(p, "center", where);
    c.axis = V3(p, "axis", where).normalized();
    c.radius = Num(p, "radius", where);
    c.height = Num(p, "height", where);
    return c;
  }
  if (type == "sphere") return core::Sphere{V3(p, "center", where), Num(p, "radius", where)};
  if (type == "rotational") {
    core::Rotational r;
    r.base = V3(p, "base", where);
    r.axis = V3(p, "axis", where).normalized();
    for (const auto& rh : At(p, "profile", where)) {
      if (!rh.is_array() || rh.size() != 2) throw FieldError{where + ".profile: expected [radius, height] pairs"};
      r.profile.emplace_back(rh[0].get<double>(), rh[1].get<double>());
    }
    return r;
  }
  if (type == "freeform") return Freeform{};
  if (type == "plane") {
    BoundedPlane bp;
    bp.plane.normal = V3(p, "normal", where).normalized();
    bp.plane.d = Num(p, "d", where);
    bp.boundary = Poly(At(p, "boundary", where), where + ".boundary");
    return bp;
  }
  throw FieldError{where + ".type: '" + type + "' is not one of box, cylinder, sphere, rotational, plane"};
}
}  // namespace

Status WriteWorldModel(const fs::path& dir_given, const WorldModel& model, const core::PointCloud& segments) {
  const fs::path dir = dir_given.has_filename() ? dir_given : dir_given.parent_path();  // "model/" is the folder model
  std::error_code ec;
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) return Status::Fail(dir.string() + ": folder " + parent.string() + " does not exist");
  const fs::path tmp = parent / ("." + dir.filename().string() + ".tmp" + std::to_string(::getpid()));
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp / "objects", ec);
  if (ec) return Status::Fail(dir.string() + ": cannot create " + tmp.string() + ": " + ec.message());
  auto fail = [&](const Status& s) {
    fs::remove_all(tmp, ec);
    return s;
  };
  json j = {{"format", "s2g-world/1"}, {"frame", "world, metres"}};
  j["derived"] = {{"up", Vec(model.derived.up)},
                  {"up_source", model.derived.up_source},
                  {"up_from_image_up_deg", model.derived.up_from_image_up_deg},
                  {"noise_sigma_m", model.derived.noise_sigma_m},
                  {"noise_sigma_by_range_m", model.derived.noise_sigma_by_range_m},
                  {"range_bin_m", model.derived.range_bin_m},
                  {"inlier_threshold_m", model.derived.inlier_threshold_m}};
  if (!model.empty_reason.empty()) j["empty_reason"] = model.empty_reason;
  j["support_planes"] = json::array();
  for (const auto& s : model.support_planes)
    j["support_planes"].push_back({{"label", s.label},
                                   {"normal", Vec(s.plane.plane.normal)},
                                   {"d", s.plane.plane.d},
                                   {"boundary", Boundary(s.plane.boundary)}});
  j["objects"] = json::array();
  for (const auto& o : model.objects) {
    const std::string mesh = "objects/" + std::to_string(o.label) + ".ply";
    if (Status s = core::WriteMesh(tmp / mesh, o.mesh); !s) return fail(s);
    json rejected = json::array();
    for (const auto& r : o.rejected)
      rejected.push_back({{"type", r.type}, {"plausibility", r.plausibility}, {"inliers", r.inliers}});
    json remainder = json::array();
    for (const auto& r : o.remainder) remainder.push_back({{"points", r.points}, {"faces", r.faces}});
    json mirror = nullptr;
    if (o.mirror)
      mirror = {{"normal", Vec(o.mirror->plane.normal)}, {"d", o.mirror->plane.d}, {"symmetry_m", o.mirror->symmetry_m},
                {"plausibility", o.mirror->plausibility}, {"accepted", o.mirror->accepted}};
    j["objects"].push_back({{"label", o.label},
                            {"type", o.type()},
                            {"params", Params(o.params)},
                            {"mesh", mesh},
                            {"stands_on", {{"normal", Vec(o.stands_on.normal)}, {"d", o.stands_on.d}}},
                            {"visible_fraction", o.visible_fraction},
                            {"plausibility", o.plausibility},
                            {"seen_faces", o.seen_faces},
                            {"one_side_only", o.one_side_only},
                            {"rejected", rejected},
                            {"completion", o.completion},
                            {"remainder", remainder},
                            {"remainder_open", o.RemainderOpen()},
                            {"mirror", mirror},
                            {"segment_points", o.segment_points},
                            {"fit", {{"inliers", o.fit_inliers},
                                     {"rms", o.fit_rms_m},
                                     {"threshold_m", o.fit_threshold_m},
                                     {"outlier_distance_m", o.outlier_distance_m}}}});
  }
  for (std::size_t k = 0; k < model.objects.size(); ++k) {
    const ModeledObject& o = model.objects[k];
    json& jo = j["objects"][k];
    if (!o.id.empty()) jo["id"] = o.id;
    if (!o.height_boundary.empty()) {
      json h = json::array();
      for (const auto& lh : o.height_boundary)
        h.push_back(std::isnan(lh[0]) ? json(nullptr) : json::array({lh[0], lh[1]}));
      jo["height_boundary"] = {{"sector_deg", o.height_sector_deg}, {"heights", h}};
    }
  }
  if (Status s = core::WriteTextFile(tmp / "world.json", j.dump(2) + "\n"); !s) return fail(s);
  if (Status s = core::WriteMesh(tmp / "model.ply", model.SceneMesh()); !s) return fail(s);
  if (Status s = core::WritePcd(tmp / "segments.pcd", segments); !s) return fail(s);
  if (Status s = WriteWorldExports(tmp, model, dir.filename().string(), segments.X_WS); !s) return fail(s);
  fs::remove_all(dir, ec);
  fs::rename(tmp, dir, ec);
  if (ec) return fail(Status::Fail(dir.string() + ": cannot move the model into place: " + ec.message()));
  return Status::Ok();
}

core::Result<WorldModel> ReadWorldModel(const fs::path& path) {
  std::error_code ec;
  const fs::path file = fs::is_directory(path, ec) ? path / "world.json" : path;
  auto text = core::ReadTextFile(file);
  if (!text.ok()) return text.status();
  json j;
  try {
    j = json::parse(text.value());
  } catch (const json::parse_error& e) {
    return Status::Fail(file.string() + ": not valid JSON: " + e.what());
  }
  WorldModel w;
  try {
    const json& fmt = At(j, "format", "world");
    if (fmt != "s2g-world/1") return Status::Fail(file.string() + ": format is " + fmt.dump() + ", expected \"s2g-world/1\"");
    if (j.contains("derived")) {  // absent in files of earlier releases
      const json& d = j["derived"];
      w.derived.up = V3(d, "up", "derived").normalized();
      w.derived.up_source = At(d, "up_source", "derived").get<std::string>();
      w.derived.up_from_image_up_deg = Num(d, "up_from_image_up_deg", "derived");
      w.derived.noise_sigma_m = Num(d, "noise_sigma_m", "derived");
      w.derived.inlier_threshold_m = Num(d, "inlier_threshold_m", "derived");
      if (d.contains("noise_sigma_by_range_m")) {  // absent in files of earlier releases
        const json& bins = d["noise_sigma_by_range_m"];
        if (!bins.is_array()) throw FieldError{"derived.noise_sigma_by_range_m: expected an array"};
        for (std::size_t b = 0; b < bins.size(); ++b) {
          if (!bins[b].is_number()) throw FieldError{"derived.noise_sigma_by_range_m[" + std::to_string(b) + "]: expected a number"};
          w.derived.noise_sigma_by_range_m.push_back(bins[b].get<double>());
        }
        w.derived.range_bin_m = Num(d, "range_bin_m", "derived");
      }
    }
    if (j.contains("empty_reason")) {
      if (!j["empty_reason"].is_string()) throw FieldError{"empty_reason: expected a string"};
      w.empty_reason = j["empty_reason"].get<std::string>();
    }
    const json& sp = At(j, "support_planes", "world");
    for (std::size_t i = 0; i < sp.size(); ++i) {
      const std::string where = "support_planes[" + std::to_string(i) + "]";
      SupportPlane s;
      s.label = static_cast<std::uint32_t>(Num(sp[i], "label", where));
      s.plane.plane.normal = V3(sp[i], "normal", where).normalized();
      s.plane.plane.d = Num(sp[i], "d", where);
      if (sp[i].contains("boundary")) s.plane.boundary = Poly(sp[i]["boundary"], where + ".boundary");
      w.support_planes.push_back(s);
    }
    const json& objs = At(j, "objects", "world");
    for (std::size_t i = 0; i < objs.size(); ++i) {
      const std::string where = "objects[" + std::to_string(i) + "]";
      const json& o = objs[i];
      ModeledObject m;
      m.label = static_cast<std::uint32_t>(Num(o, "label", where));
      const json& type = At(o, "type", where);
      if (!type.is_string()) throw FieldError{where + ".type: expected a string"};
      m.params = ParseParams(type.get<std::string>(), At(o, "params", where), where + ".params");
      if (o.contains("stands_on")) {  // since issue 6; before, every object stood on the first support plane
        const json& so = o["stands_on"];
        m.stands_on = {V3(so, "normal", where + ".stands_on").normalized(), Num(so, "d", where + ".stands_on")};
      } else if (!w.support_planes.empty()) {
        m.stands_on = w.support_planes.front().plane.plane;
      }
      m.visible_fraction = Num(o, "visible_fraction", where);
      if (o.contains("plausibility")) m.plausibility = Num(o, "plausibility", where);  // since issue 6
      if (o.contains("seen_faces")) m.seen_faces = static_cast<int>(Num(o, "seen_faces", where));
      if (o.contains("one_side_only")) m.one_side_only = At(o, "one_side_only", where).get<bool>();
      if (o.contains("rejected"))
        for (const json& r : At(o, "rejected", where)) {
          const std::string rw = where + ".rejected";
          const json& rt = At(r, "type", rw);
          if (!rt.is_string()) throw FieldError{rw + ".type: expected a string"};
          m.rejected.push_back({rt.get<std::string>(), Num(r, "plausibility", rw),
                                static_cast<std::size_t>(Num(r, "inliers", rw))});
        }
      m.completion = At(o, "completion", where).get<std::string>();
      if (o.contains("remainder"))  // since issue 6
        for (const json& r : At(o, "remainder", where)) {
          const std::string rw = where + ".remainder";
          m.remainder.push_back({static_cast<std::size_t>(Num(r, "points", rw)), static_cast<std::size_t>(Num(r, "faces", rw))});
        }
      if (o.contains("mirror") && !o["mirror"].is_null()) {
        const json& mj = o["mirror"];
        const std::string mw = where + ".mirror";
        m.mirror = Mirror{{V3(mj, "normal", mw).normalized(), Num(mj, "d", mw)}, Num(mj, "symmetry_m", mw),
                          Num(mj, "plausibility", mw), At(mj, "accepted", mw).get<bool>()};
      }
      if (o.contains("id")) m.id = At(o, "id", where).get<std::string>();
      if (o.contains("height_boundary")) {
        const json& hb = o["height_boundary"];
        const std::string hw = where + ".height_boundary";
        m.height_sector_deg = Num(hb, "sector_deg", hw);
        for (const json& h : At(hb, "heights", hw)) {
          if (h.is_null()) m.height_boundary.emplace_back(NAN, NAN);
          else if (h.is_array() && h.size() == 2 && h[0].is_number() && h[1].is_number())
            m.height_boundary.emplace_back(h[0].get<double>(), h[1].get<double>());
          else throw FieldError{hw + ".heights: expected [min, max] pairs or null"};
        }
      }
      const json& fit = At(o, "fit", where);
      m.fit_inliers = static_cast<std::size_t>(Num(fit, "inliers", where + ".fit"));
      m.fit_rms_m = Num(fit, "rms", where + ".fit");
      if (fit.contains("threshold_m")) {  // absent in files of earlier releases
        m.fit_threshold_m = Num(fit, "threshold_m", where + ".fit");
        m.outlier_distance_m = Num(fit, "outlier_distance_m", where + ".fit");
      }
      const json& mesh = At(o, "mesh", where);
      if (!mesh.is_string()) throw FieldError{where + ".mesh: expected a file name"};
      auto mm = core::ReadMesh(file.parent_path() / mesh.get<std::string>());
      if (!mm.ok()) return Status::Fail(file.string() + ": " + where + ".mesh: " + mm.status().message());
      m.mesh = std::move(mm).value();
      w.objects.push_back(std::move(m));
    }
  } catch (const FieldError& e) {
    return Status::Fail(file.string() + ": " + e.message);
  } catch (const json::exception& e) {
    return Status::Fail(file.string() + ": " + e.what());
  }
  return w;
}

}  // namespace s2g::modeling
