#include "s2g/core/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace s2g::core {
namespace {
std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::string NearestKey(const std::string& key, const std::vector<std::string>& valid) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& v : valid) {
    const std::size_t d = EditDistance(key, v);
    if (d < best_d) best_d = d, best = v;
  }
  return best;
}

std::string UnknownKey(const std::string& key, const std::set<std::string>& allowed) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  return "unknown key '" + key + "' (did you mean '" + NearestKey(key, {allowed.begin(), allowed.end()}) +
         "'? expected one of: " + list + ")";
}

void YamlReader::Fail(const YAML::Node& node, const std::string& where, const std::string& what) const {
  throw YamlError{Line(node) + ": " + where + ": " + what};
}

std::string YamlReader::Line(const YAML::Node& node) const {
  return source_ + (node.Mark().line >= 0 ? ":" + std::to_string(node.Mark().line + 1) : "");
}

void YamlReader::CheckKeys(const YAML::Node& node, const std::string& where, const std::set<std::string>& allowed) const {
  if (!node.IsMap()) Fail(node, where, "expected a mapping of keys");
  std::set<std::string> seen;
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!seen.insert(key).second) Fail(kv.first, where, "key '" + key + "' given twice");
    if (!allowed.count(key)) Fail(kv.first, where, UnknownKey(key, allowed));
  }
}

double YamlReader::Number(const YAML::Node& node, const std::string& where) const {
  if (!node.IsScalar()) Fail(node, where, "expected a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    Fail(node, where, "expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) Fail(node, where, "expected a finite number, got '" + node.Scalar() + "'");
  return v;
}

double YamlReader::Positive(const YAML::Node& node, const std::string& where) const {
  const double v = Number(node, where);
  if (v <= 0) Fail(node, where, "must be positive, got " + node.Scalar());
  return v;
}

double YamlReader::NonNegative(const YAML::Node& node, const std::string& where) const {
  const double v = Number(node, where);
  if (v < 0) Fail(node, where, "must be >= 0, got " + node.Scalar());
  return v;
}

int YamlReader::Integer(const YAML::Node& node, const std::string& where) const {
  if (!node.IsScalar()) Fail(node, where, "expected an integer");
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    Fail(node, where, "expected an integer, got '" + node.Scalar() + "'");
  }
}

std::string YamlReader::String(const YAML::Node& node, const std::string& where) const {
  if (!node.IsScalar()) Fail(node, where, "expected a string");
  return node.Scalar();
}

std::string YamlReader::NonEmptyString(const YAML::Node& node, const std::string& where) const {
  if (!node || !node.IsScalar() || node.Scalar().empty()) Fail(node, where, "expected a non-empty string");
  return node.Scalar();
}

Eigen::VectorXd YamlReader::Vector(const YAML::Node& node, const std::string& where, int n) const {
  if (!node.IsSequence() || static_cast<int>(node.size()) != n)
    Fail(node, where, "expected a list of " + std::to_string(n) + " numbers");
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = Number(node[i], where + "[" + std::to_string(i) + "]");
  return v;
}

YAML::Node YamlReader::Required(const YAML::Node& map, const std::string& key, const std::string& where) const {
  const YAML::Node n = map[key];
  if (!n) Fail(map, where, "missing required key '" + key + "'");
  return n;
}

}  // namespace s2g::core
