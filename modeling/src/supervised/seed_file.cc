// The seed file of supervised modeling (supervised.h): YAML, format "s2g-seeds/1".
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "s2g/core/io.h"
#include "s2g/core/yaml_reader.h"
#include "s2g/modeling/supervised.h"

namespace s2g::modeling {
using core::Status;

namespace {

constexpr const char* kFormat = "s2g-seeds/1";
/// Seeds closer than this are one point given twice (the scans' noise is millimetres; assumed).
constexpr double kCoincidentSeedM = 1e-3;
/// Plane seeds whose spread across their best line is below this are collinear: they span no plane
/// (assumed: 1 mm, as for coincident seeds).
constexpr double kCollinearSeedM = 1e-3;

const std::map<std::string, SeedOpKind>& Kinds() {
  static const std::map<std::string, SeedOpKind> kinds = {
      {"plane", SeedOpKind::kPlane},           {"cylinder", SeedOpKind::kCylinder},
      {"random_surface", SeedOpKind::kRandomSurface}, {"intersect", SeedOpKind::kIntersect},
      {"corner", SeedOpKind::kCorner},         {"cylinder_on_plane", SeedOpKind::kCylinderOnPlane},
      {"box_from_planes", SeedOpKind::kBoxFromPlanes}};
  return kinds;
}

class Parser : public core::YamlReader {
 public:
  using core::YamlReader::YamlReader;

  Eigen::Vector3d Point(const YAML::Node& node, const std::string& where) const { return Vector(node, where, 3); }
  std::vector<Eigen::Vector3d> Points(const YAML::Node& node, const std::string& where) const {
    if (!node.IsSequence() || node.size() == 0) Fail(node, where, "expected a list of [x, y, z] points");
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < node.size(); ++i) out.push_back(Point(node[i], where + "[" + std::to_string(i) + "]"));
    return out;
  }

  SeedOp Op(const YAML::Node& node, const std::string& where0, const std::map<std::string, SeedOpKind>& earlier) const {
    if (!node.IsMap()) Fail(node, where0, "expected a mapping {op, id, ...}");
    SeedOp op;
    op.where = Line(node);
    if (!node["op"]) Fail(node, where0, "missing required key 'op'");
    const std::string name = NonEmptyString(node["op"], where0 + ".op");
    const auto kind = Kinds().find(name);
    if (kind == Kinds().end()) {
      std::string list;
      for (const auto& [k, v] : Kinds()) list += (list.empty() ? "" : ", ") + k;
      Fail(node["op"], where0 + ".op", "unknown operation '" + name + "' (expected one of: " + list + ")");
    }
    op.kind = kind->second;
    if (!node["id"]) Fail(node, where0 + " (" + name + ")", "missing required key 'id'");
    op.id = NonEmptyString(node["id"], where0 + ".id");
    const std::string where = where0 + " (" + name + " '" + op.id + "')";
    if (earlier.count(op.id)) Fail(node["id"], where, "id '" + op.id + "' is used by an earlier operation");

    auto ref = [&](const YAML::Node& n, const std::string& field, std::initializer_list<SeedOpKind> kinds) {
      const std::string id = NonEmptyString(n, where + "." + field);
      const auto it = earlier.find(id);
      if (it == earlier.end()) Fail(n, where + "." + field, "'" + id + "' is no earlier operation's id");
      bool fits = false;
      std::string names;
      for (SeedOpKind k : kinds) fits |= it->second == k, names += (names.empty() ? "" : " or ") + SeedOpName(k);
      if (!fits) Fail(n, where + "." + field, "'" + id + "' is a " + SeedOpName(it->second) + ", expected a " + names);
      return id;
    };
    auto refs = [&](std::size_t n) {
      CheckKeys(node, where, {"op", "id", "planes"});
      const YAML::Node p = node["planes"];
      if (!p || !p.IsSequence() || p.size() != n)
        Fail(p ? p : node, where + ".planes", "expected a list of " + std::to_string(n) + " plane ids");
      std::set<std::string> distinct;
      for (std::size_t i = 0; i < n; ++i) {
        op.refs.push_back(ref(p[i], "planes[" + std::to_string(i) + "]", {SeedOpKind::kPlane}));
        if (!distinct.insert(op.refs.back()).second) Fail(p[i], where + ".planes", "plane '" + op.refs.back() + "' given twice");
      }
    };
    auto seeds = [&](std::set<std::string> also = {}) {
      also.insert({"op", "id", "seed", "seeds"});
      CheckKeys(node, where, also);
      if (node["seed"] && node["seeds"]) Fail(node, where, "give either 'seed' or 'seeds', not both");
      if (node["seed"]) op.seeds = {Point(node["seed"], where + ".seed")};
      else if (node["seeds"]) op.seeds = Points(node["seeds"], where + ".seeds");
      else Fail(node, where, "missing required key 'seeds' (or 'seed' for the one-seed variant)");
      const YAML::Node at = node["seed"] ? node["seed"] : node["seeds"];
      for (std::size_t i = 0; i < op.seeds.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
          if ((op.seeds[i] - op.seeds[j]).norm() < kCoincidentSeedM)
            Fail(at, where + ".seeds", "seeds " + std::to_string(j) + " and " + std::to_string(i) + " coincide");
      return at;
    };

    switch (op.kind) {
      case SeedOpKind::kPlane: {
        const YAML::Node at = seeds({"support"});
        if (const YAML::Node sup = node["support"]) {
          if (!sup.IsScalar() || (sup.Scalar() != "true" && sup.Scalar() != "false"))
            Fail(sup, where + ".support", "expected true or false");
          op.support = sup.Scalar() == "true";
        }
        if (op.seeds.size() == 2) Fail(at, where + ".seeds", "a plane needs one seed or at least three, got 2");
        if (op.seeds.size() >= 3) {
          Eigen::Matrix3Xd s(3, static_cast<Eigen::Index>(op.seeds.size()));
          for (std::size_t i = 0; i < op.seeds.size(); ++i) s.col(static_cast<Eigen::Index>(i)) = op.seeds[i];
          const Eigen::Matrix3Xd c = s.colwise() - s.rowwise().mean();
          const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c * c.transpose() / static_cast<double>(s.cols()));
          if (std::sqrt(std::max(0.0, es.eigenvalues()[1])) < kCollinearSeedM)
            Fail(at, where + ".seeds", "the seeds are collinear: they span no plane");
        }
        break;
      }
      case SeedOpKind::kCylinder: {
        const YAML::Node at = seeds({});
        if (op.seeds.size() != 1 && op.seeds.size() != 4)
          Fail(at, where + ".seeds", "a cylinder needs one seed or four, got " + std::to_string(op.seeds.size()));
        if (op.seeds.size() == 4) {
          // The last two seeds span the arc: they must lie off the line of the first two.
          const Eigen::Vector3d d = (op.seeds[1] - op.seeds[0]).normalized();
          for (int k : {2, 3}) {
            const Eigen::Vector3d w = op.seeds[k] - op.seeds[0];
            if ((w - w.dot(d) * d).norm() < kCollinearSeedM)
              Fail(at, where + ".seeds", "seed " + std::to_string(k) + " lies on the line of seeds 0 and 1: the four seeds are collinear");
          }
        }
        break;
      }
      case SeedOpKind::kRandomSurface: {
        CheckKeys(node, where, {"op", "id", "plane", "normal", "region"});
        if (node["plane"] && node["normal"]) Fail(node, where, "give either 'plane' or 'normal', not both");
        if (node["plane"]) op.refs = {ref(node["plane"], "plane", {SeedOpKind::kPlane})};
        else if (node["normal"]) {
          const Eigen::Vector3d n = Point(node["normal"], where + ".normal");
          if (n.norm() < 1e-9) Fail(node["normal"], where + ".normal", "must not be zero");
          op.view_normal = n.normalized();
        } else Fail(node, where, "missing required key 'plane' (a plane id) or 'normal'");
        const YAML::Node r = node["region"];
        if (!r) Fail(node, where, "missing required key 'region' {min: [x, y, z], max: [x, y, z]}");
        CheckKeys(r, where + ".region", {"min", "max"});
        if (!r["min"] || !r["max"]) Fail(r, where + ".region", "expected {min: [x, y, z], max: [x, y, z]}");
        const Eigen::Vector3d lo = Point(r["min"], where + ".region.min"), hi = Point(r["max"], where + ".region.max");
        if ((hi - lo).minCoeff() <= 0) Fail(r, where + ".region", "max must exceed min in every coordinate");
        op.region = Eigen::AlignedBox3d(lo, hi);
        break;
      }
      case SeedOpKind::kIntersect: refs(2); break;
      case SeedOpKind::kCorner: refs(3); break;
      case SeedOpKind::kBoxFromPlanes: refs(3); break;
      case SeedOpKind::kCylinderOnPlane: {
        CheckKeys(node, where, {"op", "id", "cylinder", "plane"});
        for (const char* k : {"cylinder", "plane"})
          if (!node[k]) Fail(node, where, std::string("missing required key '") + k + "'");
        op.refs = {ref(node["cylinder"], "cylinder", {SeedOpKind::kCylinder}), ref(node["plane"], "plane", {SeedOpKind::kPlane})};
        break;
      }
    }
    return op;
  }
};

std::string Num(double v) {
  std::ostringstream ss;
  ss.precision(9);
  ss << v;
  return ss.str();
}
std::string Vec(const Eigen::Vector3d& p) { return "[" + Num(p.x()) + ", " + Num(p.y()) + ", " + Num(p.z()) + "]"; }

}  // namespace

std::string SeedOpName(SeedOpKind kind) {
  for (const auto& [name, k] : Kinds())
    if (k == kind) return name;
  return "?";
}

core::Result<SeedFile> ParseSeedFile(const std::string& yaml_text, const std::string& source) {
  const Parser parser(source);
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    parser.CheckKeys(root, "seed file", {"format", "operations"});
    if (root["format"] && root["format"].Scalar() != kFormat)
      parser.Fail(root["format"], "format", "expected '" + std::string(kFormat) + "', got '" + root["format"].Scalar() + "'");
    const YAML::Node ops = root["operations"];
    if (!ops || !ops.IsSequence() || ops.size() == 0) parser.Fail(ops ? ops : root, "operations", "expected a non-empty list of operations");
    SeedFile file;
    file.source = source;
    std::map<std::string, SeedOpKind> earlier;
    for (std::size_t i = 0; i < ops.size(); ++i) {
      file.ops.push_back(parser.Op(ops[i], "operations[" + std::to_string(i) + "]", earlier));
      earlier[file.ops.back().id] = file.ops.back().kind;
    }
    return file;
  } catch (const core::YamlError& e) {
    return Status::Fail(e.message);
  } catch (const YAML::Exception& e) {
    return Status::Fail(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
}

core::Result<SeedFile> ReadSeedFile(const std::filesystem::path& path) {
  auto text = core::ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseSeedFile(text.value(), path.string());
}

std::string SeedFileYaml(const SeedFile& seeds) {
  std::ostringstream y;
  y << "format: " << kFormat << "\noperations:\n";
  for (const SeedOp& op : seeds.ops) {
    y << "  - {op: " << SeedOpName(op.kind) << ", id: " << op.id;
    switch (op.kind) {
      case SeedOpKind::kPlane:
      case SeedOpKind::kCylinder:
        if (op.seeds.size() == 1) {
          y << ", seed: " << Vec(op.seeds[0]);
        } else {
          y << ", seeds: [";
          for (std::size_t i = 0; i < op.seeds.size(); ++i) y << (i ? ", " : "") << Vec(op.seeds[i]);
          y << "]";
        }
        if (op.support) y << ", support: true";
        break;
      case SeedOpKind::kRandomSurface:
        if (op.view_normal) y << ", normal: " << Vec(*op.view_normal);
        else y << ", plane: " << op.refs.at(0);
        y << ", region: {min: " << Vec(op.region.min()) << ", max: " << Vec(op.region.max()) << "}";
        break;
      case SeedOpKind::kCylinderOnPlane: y << ", cylinder: " << op.refs.at(0) << ", plane: " << op.refs.at(1); break;
      default:
        y << ", planes: [";
        for (std::size_t i = 0; i < op.refs.size(); ++i) y << (i ? ", " : "") << op.refs[i];
        y << "]";
    }
    y << "}\n";
  }
  return y.str();
}

core::Status WriteSeedFile(const std::filesystem::path& path, const SeedFile& seeds) {
  return core::WriteTextFile(path, SeedFileYaml(seeds));
}

}  // namespace s2g::modeling
