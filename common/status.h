// Status and Result: the one error type of luxpose.
//
// A Status is a code and a message; its codes are gRPC's, so the service layer maps
// them one-to-one. Result<T> holds either a value or a non-OK Status. Both are plain
// values: copy them freely; const methods are safe from any thread.
#pragma once

#include <cassert>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace luxpose {

// Numbered as grpc::StatusCode.
enum class Code {
  kOk = 0,
  kCancelled = 1,
  kUnknown = 2,
  kInvalidArgument = 3,
  kDeadlineExceeded = 4,
  kNotFound = 5,
  kAlreadyExists = 6,
  kPermissionDenied = 7,
  kResourceExhausted = 8,
  kFailedPrecondition = 9,
  kAborted = 10,
  kOutOfRange = 11,
  kUnimplemented = 12,
  kInternal = 13,
  kUnavailable = 14,
  kDataLoss = 15,
  kUnauthenticated = 16,
};

// The canonical upper-case name of a code ("INVALID_ARGUMENT").
const char* CodeName(Code code);

// What a client can act on without reading the message (Google AIP-193's ErrorInfo):
// an UPPER_SNAKE reason from a closed set (docs/api.md lists them) and the facts behind
// it as key/value pairs ("axis" "lux", "value" "320", ...), in a stable order.
struct ErrorInfo {
  std::string reason;
  std::vector<std::pair<std::string, std::string>> metadata;

  // The value of `key`; empty when absent.
  const std::string& Get(const std::string& key) const;
};

class Status {
 public:
  Status() = default;
  Status(Code code, std::string message) : code_(code), message_(std::move(message)) {}
  Status(Code code, std::string message, ErrorInfo info)
      : code_(code),
        message_(std::move(message)),
        info_(std::make_shared<const ErrorInfo>(std::move(info))) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  const std::string& message() const { return message_; }
  // Why, for a machine: null when the error names no reason of its own (the wire then
  // gives the code's name).
  const ErrorInfo* info() const { return info_.get(); }
  // The reason: info's, else the code's name ("OUTSIDE_LUX_SPAN", "NOT_FOUND").
  std::string reason() const;
  // The same error, its message after `prefix` ("measurement 3: "), and `key` `value`
  // added to its metadata when `key` is not empty.
  Status Prefixed(const std::string& prefix, const std::string& key = "",
                  const std::string& value = "") const;
  // "NOT_FOUND: camera 'cam-1' is not registered"
  std::string ToString() const;

 private:
  Code code_ = Code::kOk;
  std::string message_;
  std::shared_ptr<const ErrorInfo> info_;  // shared: a Status stays cheap to copy
};

inline Status InvalidArgument(std::string m) {
  return {Code::kInvalidArgument, std::move(m)};
}
inline Status InvalidArgument(std::string m, ErrorInfo info) {
  return {Code::kInvalidArgument, std::move(m), std::move(info)};
}
inline Status NotFound(std::string m) { return {Code::kNotFound, std::move(m)}; }
inline Status NotFound(std::string m, ErrorInfo info) {
  return {Code::kNotFound, std::move(m), std::move(info)};
}
inline Status AlreadyExists(std::string m) {
  return {Code::kAlreadyExists, std::move(m)};
}
inline Status FailedPrecondition(std::string m) {
  return {Code::kFailedPrecondition, std::move(m)};
}
inline Status OutOfRange(std::string m) { return {Code::kOutOfRange, std::move(m)}; }
inline Status ResourceExhausted(std::string m) {
  return {Code::kResourceExhausted, std::move(m)};
}
inline Status Internal(std::string m) { return {Code::kInternal, std::move(m)}; }
inline Status Aborted(std::string m) { return {Code::kAborted, std::move(m)}; }

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  // An error, never OK: a Result without a value must say why (asserted; a release
  // build turns the mistake into INTERNAL rather than an empty value read as OK).
  Result(Status status) : status_(std::move(status)) {  // NOLINT: implicit by design
    assert(!status_.ok() && "a Result is a value or an error, never an OK status alone");
    if (status_.ok()) status_ = Status(Code::kInternal, "a result without a value");
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  const T& value() const& { return *value_; }
  T& value() & { return *value_; }
  T&& value() && { return std::move(*value_); }
  const T& operator*() const& { return *value_; }
  T& operator*() & { return *value_; }
  const T* operator->() const { return &*value_; }
  T* operator->() { return &*value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace luxpose

#define LUXPOSE_RETURN_IF_ERROR(expr) \
  do {                                \
    ::luxpose::Status _st = (expr);   \
    if (!_st.ok()) return _st;        \
  } while (0)

// Evaluates `expr`, a Result<T>; returns its status from the enclosing function when it
// is not OK, else moves its value into `lhs` (a declaration such as `auto x` or an
// existing variable). Usable once per line.
#define LUXPOSE_ASSIGN_OR_RETURN(lhs, expr) \
  LUXPOSE_ASSIGN_OR_RETURN_IMPL_(LUXPOSE_STATUS_CONCAT_(_result_, __LINE__), lhs, expr)
#define LUXPOSE_ASSIGN_OR_RETURN_IMPL_(result, lhs, expr) \
  auto result = (expr);                                   \
  if (!result.ok()) return result.status();               \
  lhs = std::move(result).value()
#define LUXPOSE_STATUS_CONCAT_(a, b) LUXPOSE_STATUS_CONCAT_IMPL_(a, b)
#define LUXPOSE_STATUS_CONCAT_IMPL_(a, b) a##b
