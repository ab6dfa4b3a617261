#include "model/refusal.h"

#include <cctype>
#include <charconv>

#include "common/text.h"

namespace luxpose {
namespace {

std::string Of(const Measurement& m) {
  return "measurement (x " + ShowNumber(m.x_mm, 6) + ", y " + ShowNumber(m.y_mm, 6) +
         ", z " + ShowNumber(m.z_mm, 6) + " mm, lux " + ShowNumber(m.lux, 6) + ")";
}

std::string Version(const Refusal& r) { return "version " + std::to_string(r.version); }

std::string OutsideMessage(const Refusal& r) {
  std::string out = (r.measured ? Of(*r.measured) : std::string("measurement")) +
                    " is outside what light range " + r.range_name + " of " + Version(r) +
                    " was tested on";
  if (!r.axis.empty() && r.value)
    out += ", in " + r.axis + " (" + ShowNumber(*r.value, 4) + ")";
  return out + ": " + r.accepted;
}

std::string MessageOf(const Refusal& r) {
  switch (r.reason) {
    case Reason::kInvalidMeasurement:
      return "measurement " + r.axis + ": " + r.detail;
    case Reason::kOutsideLuxSpan:
    case Reason::kOutsideDepthSpan:
    case Reason::kOutsideImageSpan:
    case Reason::kOutsideLateralSpan:  // IsOutside
      return OutsideMessage(r);
    case Reason::kNonFinite:
      return Version(r) + " gives no finite " + r.axis +
             " for this measurement: it lies too far outside what the version was "
             "trained on";
    case Reason::kSkippedRange:
      return "lux " + ShowNumber(r.value.value_or(0), 6) + " falls into light range " +
             r.range_name + " of " + Version(r) +
             ", which was not fitted: " + r.detail.substr(0, 160);
    case Reason::kVersionQuarantined:
      return Version(r) +
             " is quarantined and serves nothing: " + r.detail.substr(0, 160) +
             "; point the alias at a sound version";
    case Reason::kNoInterval:
      return Version(r) + " cannot give a " + ShowNumber(r.value.value_or(0) * 100, 6) +
             "% interval: that needs at least " + r.detail +
             " held-out residuals; lower the confidence";
    case Reason::kNoModel:
      return "camera " + Quoted(r.camera_id) + " has no trained model; train it first";
  }
  return "refused";
}

ErrorInfo InfoOf(const Refusal& r) {
  ErrorInfo info{ReasonName(r.reason), {}};
  auto add = [&](const char* key, std::string v) { info.metadata.emplace_back(key, v); };
  if (!r.axis.empty()) add("axis", r.axis);
  if (r.value) add("value", MetadataNumber(*r.value));
  if (r.lo) add("lo", MetadataNumber(*r.lo));
  if (r.hi) add("hi", MetadataNumber(*r.hi));
  if (r.version > 0) add("version", std::to_string(r.version));
  if (r.range) add("range", std::to_string(*r.range));
  if (!r.camera_id.empty()) add("camera_id", Printable(r.camera_id, 64));
  if (r.reason == Reason::kNoInterval) add("residuals_needed", r.detail);
  return info;
}

}  // namespace

const char* ReasonName(Reason r) {
  switch (r) {
    case Reason::kInvalidMeasurement:
      return "INVALID_MEASUREMENT";
    case Reason::kOutsideLuxSpan:
      return "OUTSIDE_LUX_SPAN";
    case Reason::kOutsideDepthSpan:
      return "OUTSIDE_DEPTH_SPAN";
    case Reason::kOutsideImageSpan:
      return "OUTSIDE_IMAGE_SPAN";
    case Reason::kOutsideLateralSpan:
      return "OUTSIDE_LATERAL_SPAN";
    case Reason::kNonFinite:
      return "NON_FINITE";
    case Reason::kSkippedRange:
      return "SKIPPED_RANGE";
    case Reason::kVersionQuarantined:
      return "VERSION_QUARANTINED";
    case Reason::kNoInterval:
      return "NO_INTERVAL";
    case Reason::kNoModel:
      return "NO_MODEL";
  }
  return "UNKNOWN";
}

std::string ReasonLabel(const std::string& reason_name) {
  std::string out = reason_name;
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

Code CodeOf(Reason r) {
  switch (r) {
    case Reason::kInvalidMeasurement:
      return Code::kInvalidArgument;
    case Reason::kOutsideLuxSpan:
    case Reason::kOutsideDepthSpan:
    case Reason::kOutsideImageSpan:
    case Reason::kOutsideLateralSpan:
    case Reason::kNonFinite:
      return Code::kOutOfRange;
    case Reason::kSkippedRange:
    case Reason::kVersionQuarantined:
    case Reason::kNoInterval:
    case Reason::kNoModel:
      return Code::kFailedPrecondition;
  }
  return Code::kInternal;
}

std::optional<Reason> ReasonOf(const Status& s) {
  if (s.ok() || s.info() == nullptr) return std::nullopt;
  for (int r = 0; r <= static_cast<int>(Reason::kNoModel); ++r)
    if (s.info()->reason == ReasonName(static_cast<Reason>(r)))
      return static_cast<Reason>(r);
  return std::nullopt;
}

bool IsRefusal(const Status& s) { return ReasonOf(s).has_value(); }

bool IsOutside(Reason r) {
  return r == Reason::kOutsideLuxSpan || r == Reason::kOutsideDepthSpan ||
         r == Reason::kOutsideImageSpan || r == Reason::kOutsideLateralSpan;
}

Status ToStatus(const Refusal& r) {
  return Status(CodeOf(r.reason), MessageOf(r), InfoOf(r));
}

std::string MetadataNumber(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc()) return ShowNumber(v, 17);
  return std::string(buf, end);
}

}  // namespace luxpose
