#pragma once
/// Errors and results (DESIGN.md "Three kinds of error"):
/// - internal invariants are assert()s;
/// - misuse of the public API throws core::Error with the offending values;
/// - expected failures at file and parse boundaries return a Status (or Result<T>) that names the
///   file, line/field and what was wrong.
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace s2g::core {

/// Thrown on misuse of the public API (invalid options, inconsistent sizes).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Outcome of a stage or of reading a file. `ok()` or a human-readable message.
class Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Fail(std::string message) { return Status(std::move(message)); }
  bool ok() const { return !message_.has_value(); }
  explicit operator bool() const { return ok(); }
  /// "ok" when ok, otherwise the failure message.
  const std::string& message() const {
    static const std::string kOk = "ok";
    return message_ ? *message_ : kOk;
  }

 private:
  explicit Status(std::string message) : message_(std::move(message)) {}
  std::optional<std::string> message_;
};

/// A value or the Status saying why there is none.
template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT(runtime/explicit)
  Result(Status status) : status_(std::move(status)) {  // NOLINT(runtime/explicit)
    if (status_.ok()) throw Error("Result constructed from an ok Status without a value");
  }
  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  const T& value() const& {
    if (!value_) throw Error("Result::value() on a failed result: " + status_.message());
    return *value_;
  }
  T& value() & {
    if (!value_) throw Error("Result::value() on a failed result: " + status_.message());
    return *value_;
  }
  T&& value() && {
    if (!value_) throw Error("Result::value() on a failed result: " + status_.message());
    return std::move(*value_);
  }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace s2g::core
