#pragma once
/// Reading hand-written YAML files (scenes, seed files, grippers) with messages that name the file,
/// the line and the field: "source:line: where: problem". Include only from .cc files that link
/// yaml-cpp; the readers throw YamlError, which the file's entry point turns into a core::Status.
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

namespace s2g::core {

/// A parse failure, its message complete.
struct YamlError {
  std::string message;
};

/// Of `valid`, the one nearest `key` by edit distance (Levenshtein), for "did you mean"; the first of
/// the nearest on a tie, empty when `valid` is.
std::string NearestKey(const std::string& key, const std::vector<std::string>& valid);
/// "unknown key 'key' (did you mean 'nearest'? expected one of: a, b, ...)".
std::string UnknownKey(const std::string& key, const std::set<std::string>& allowed);

class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  /// Throws YamlError "source:line: where: what" (the line of `node`, when it has one).
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& where, const std::string& what) const;
  /// "source:line" of `node`.
  std::string Line(const YAML::Node& node) const;
  /// `node` must be a mapping whose keys are all in `allowed`, none given twice.
  void CheckKeys(const YAML::Node& node, const std::string& where, const std::set<std::string>& allowed) const;
  double Number(const YAML::Node& node, const std::string& where) const;  ///< finite
  double Positive(const YAML::Node& node, const std::string& where) const;
  double NonNegative(const YAML::Node& node, const std::string& where) const;
  int Integer(const YAML::Node& node, const std::string& where) const;
  std::string String(const YAML::Node& node, const std::string& where) const;          ///< any scalar
  std::string NonEmptyString(const YAML::Node& node, const std::string& where) const;  ///< a non-empty scalar
  /// A list of exactly n finite numbers.
  Eigen::VectorXd Vector(const YAML::Node& node, const std::string& where, int n) const;
  /// map[key], failing with "missing required key" when absent.
  YAML::Node Required(const YAML::Node& map, const std::string& key, const std::string& where) const;

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

}  // namespace s2g::core
