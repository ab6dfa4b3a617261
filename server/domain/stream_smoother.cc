#include "server/domain/stream_smoother.h"

#include <cmath>
#include <string>

#include "common/text.h"

namespace luxpose::server {
namespace {

constexpr double kMaxCutoffHz = 10'000;
constexpr double kMaxBeta = 1'000;
constexpr int64_t kMaxResetAfterMs = 3'600'000;

Status CheckParameter(const char* name, double v, double max) {
  if (std::isfinite(v) && v >= 0 && v <= max) return Status();
  return InvalidArgument(std::string("filter.") + name + " " + ShowNumber(v) +
                             " is not accepted; accepted: 0 (the default) to " +
                             ShowNumber(max),
                         ErrorInfo{"INVALID_FILTER", {{"axis", name}}});
}

Status NotIncreasing(int64_t timestamp_us, int64_t last_us, const char* previous) {
  return InvalidArgument("timestamp_us " + std::to_string(timestamp_us) +
                             " is not after " + previous + ", " +
                             std::to_string(last_us) + "; timestamps must increase",
                         ErrorInfo{"TIMESTAMP_NOT_INCREASING", {}});
}

}  // namespace

Status StreamSmoother::Check(const SmoothingParams& f) {
  LUXPOSE_RETURN_IF_ERROR(CheckParameter("min_cutoff_hz", f.min_cutoff_hz, kMaxCutoffHz));
  LUXPOSE_RETURN_IF_ERROR(CheckParameter("beta", f.beta, kMaxBeta));
  LUXPOSE_RETURN_IF_ERROR(CheckParameter("d_cutoff_hz", f.d_cutoff_hz, kMaxCutoffHz));
  if (f.reset_after_ms < 0 || f.reset_after_ms > kMaxResetAfterMs) {
    return InvalidArgument("filter.reset_after_ms " + std::to_string(f.reset_after_ms) +
                               " is not accepted; accepted: 0 (the default, 500 ms) to " +
                               std::to_string(kMaxResetAfterMs) + " (one hour)",
                           ErrorInfo{"INVALID_FILTER", {{"axis", "reset_after_ms"}}});
  }
  return Status();
}

Status StreamSmoother::Apply(const SmoothingParams* params, int64_t timestamp_us,
                             bool reset, PredictOutcome& answer) {
  if (params) {
    LUXPOSE_RETURN_IF_ERROR(Check(*params));
    OneEuroParams p;
    if (params->min_cutoff_hz > 0) p.min_cutoff_hz = params->min_cutoff_hz;
    p.beta = params->beta;
    if (params->d_cutoff_hz > 0) p.d_cutoff_hz = params->d_cutoff_hz;
    for (OneEuroFilter* axis : {&x_, &y_, &z_}) axis->set_params(p);
    const int64_t after_ms =
        params->reset_after_ms > 0 ? params->reset_after_ms : kDefaultResetAfterMs;
    reset_after_us_ = 1000 * after_ms;
    active_ = true;
  }
  if (!active_) return Status();

  double dt_s = kDefaultFrameS;
  if (timestamp_us != 0) {
    if (last_us_ != 0 && timestamp_us <= last_us_)
      return NotIncreasing(timestamp_us, last_us_, "the previous one");
    if (last_us_ != 0) dt_s = static_cast<double>(timestamp_us - last_us_) * 1e-6;
    last_us_ = timestamp_us;
  }
  if (reset || dt_s * 1e6 > static_cast<double>(reset_after_us_)) {
    for (OneEuroFilter* axis : {&x_, &y_, &z_}) axis->Reset();
  }
  Correction& c = answer.correction;
  const double z = c.z_mm;
  const double smoothed = z_.Filter(z, dt_s);
  answer.unfiltered_z_mm = z;
  c.z_mm = smoothed;
  c.x_mm = x_.Filter(c.x_mm, dt_s);
  c.y_mm = y_.Filter(c.y_mm, dt_s);
  if (c.has_interval) {
    c.z_lo_mm += smoothed - z;
    c.z_hi_mm += smoothed - z;
  }
  answer.filtered = true;
  return Status();
}

Status FrameSmoother::Apply(const SmoothingParams* params, int64_t timestamp_us,
                            FramePrediction& frame) {
  if (params) params_ = *params;
  if (!params_) return Status();
  if (timestamp_us != 0 && last_us_ != 0 && timestamp_us <= last_us_)
    return NotIncreasing(timestamp_us, last_us_, "the previous frame's");
  if (timestamp_us != 0) last_us_ = timestamp_us;
  std::map<int, StreamSmoother> kept;
  for (MarkerCorrection& m : frame.markers) {
    auto it = markers_.find(m.pose.id);
    StreamSmoother s = it != markers_.end() ? it->second : StreamSmoother();
    LUXPOSE_RETURN_IF_ERROR(s.Apply(&*params_, timestamp_us, false, m.outcome));
    kept[m.pose.id] = s;
  }
  markers_ = std::move(kept);  // a marker not in this frame was lost: it starts again
  return Status();
}

}  // namespace luxpose::server
