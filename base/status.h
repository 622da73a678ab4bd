#pragma once
// Errors cross layer boundaries as values: a Status (code + message) or a Result<T>.
// Messages name the file and line, the field or the joint that is wrong.

#include <optional>
#include <string>
#include <utility>

namespace motionkb {

enum class StatusCode {
  kOk,
  kInvalidArgument,     // the caller's input is malformed (a bad file, flag or field)
  kNotFound,            // a named clip, group or skeleton does not exist
  kAlreadyExists,       // a name is taken
  kFailedPrecondition,  // the operation does not fit the current state
  kIoError,             // the operating system or SQLite failed to read or write
  kCorruption,          // stored data does not decode or breaks an invariant
  kInternal,            // a bug in motionkb
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return {}; }
  static Status InvalidArgument(std::string m) {
    return {StatusCode::kInvalidArgument, std::move(m)};
  }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status AlreadyExists(std::string m) { return {StatusCode::kAlreadyExists, std::move(m)}; }
  static Status FailedPrecondition(std::string m) {
    return {StatusCode::kFailedPrecondition, std::move(m)};
  }
  static Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
  static Status Corruption(std::string m) { return {StatusCode::kCorruption, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "not found: clip 'x' does not exist"
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// A value or the Status saying why there is none.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}         // NOLINT(google-explicit-constructor)
  Result(Status status) : status_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    if (status_.ok()) status_ = Status::Internal("Result constructed from an OK status");
  }

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace motionkb

// Returns the status from the enclosing function when it is not OK.
#define MOTIONKB_RETURN_IF_ERROR(expr)                   \
  do {                                                   \
    ::motionkb::Status motionkb_status_ = (expr);        \
    if (!motionkb_status_.ok()) return motionkb_status_; \
  } while (0)
