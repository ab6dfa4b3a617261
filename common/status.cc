#include "common/status.h"

namespace luxpose {

const char* CodeName(Code code) {
  switch (code) {
    case Code::kOk:
      return "OK";
    case Code::kCancelled:
      return "CANCELLED";
    case Code::kUnknown:
      return "UNKNOWN";
    case Code::kInvalidArgument:
      return "INVALID_ARGUMENT";
    case Code::kDeadlineExceeded:
      return "DEADLINE_EXCEEDED";
    case Code::kNotFound:
      return "NOT_FOUND";
    case Code::kAlreadyExists:
      return "ALREADY_EXISTS";
    case Code::kPermissionDenied:
      return "PERMISSION_DENIED";
    case Code::kResourceExhausted:
      return "RESOURCE_EXHAUSTED";
    case Code::kFailedPrecondition:
      return "FAILED_PRECONDITION";
    case Code::kAborted:
      return "ABORTED";
    case Code::kOutOfRange:
      return "OUT_OF_RANGE";
    case Code::kUnimplemented:
      return "UNIMPLEMENTED";
    case Code::kInternal:
      return "INTERNAL";
    case Code::kUnavailable:
      return "UNAVAILABLE";
    case Code::kDataLoss:
      return "DATA_LOSS";
    case Code::kUnauthenticated:
      return "UNAUTHENTICATED";
  }
  return "UNKNOWN";
}

const std::string& ErrorInfo::Get(const std::string& key) const {
  static const std::string kNone;
  for (const auto& [k, v] : metadata)
    if (k == key) return v;
  return kNone;
}

std::string Status::reason() const {
  if (ok()) return "";
  if (info_ && !info_->reason.empty()) return info_->reason;
  return CodeName(code_);
}

Status Status::Prefixed(const std::string& prefix, const std::string& key,
                        const std::string& value) const {
  if (ok()) return *this;
  Status out = *this;
  out.message_ = prefix + message_;
  if (!key.empty()) {
    ErrorInfo info = info_ ? *info_ : ErrorInfo{};
    if (info.reason.empty()) info.reason = CodeName(code_);
    info.metadata.emplace_back(key, value);
    out.info_ = std::make_shared<const ErrorInfo>(std::move(info));
  }
  return out;
}

std::string Status::ToString() const {
  if (ok()) return "OK";
  return std::string(CodeName(code_)) + ": " + message_;
}

}  // namespace luxpose
