#include "server/grpc/stream_filter.h"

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
                         ShowNumber(max));
}

}  // namespace

Status StreamFilter::Check(const v1::OneEuroFilter& f) {
  LUXPOSE_RETURN_IF_ERROR(
      CheckParameter("min_cutoff_hz", f.min_cutoff_hz(), kMaxCutoffHz));
  LUXPOSE_RETURN_IF_ERROR(CheckParameter("beta", f.beta(), kMaxBeta));
  LUXPOSE_RETURN_IF_ERROR(CheckParameter("d_cutoff_hz", f.d_cutoff_hz(), kMaxCutoffHz));
  if (f.reset_after_ms() < 0 || f.reset_after_ms() > kMaxResetAfterMs) {
    return InvalidArgument("filter.reset_after_ms " + std::to_string(f.reset_after_ms()) +
                           " is not accepted; accepted: 0 (the default, 500 ms) to " +
                           std::to_string(kMaxResetAfterMs) + " (one hour)");
  }
  return Status();
}

Status StreamFilter::Apply(const v1::OneEuroFilter* params, int64_t timestamp_us,
                           bool reset, v1::Prediction* answer) {
  if (params) {
    const v1::OneEuroFilter& f = *params;
    LUXPOSE_RETURN_IF_ERROR(Check(f));
    OneEuroParams p;
    if (f.min_cutoff_hz() > 0) p.min_cutoff_hz = f.min_cutoff_hz();
    p.beta = f.beta();
    if (f.d_cutoff_hz() > 0) p.d_cutoff_hz = f.d_cutoff_hz();
    for (OneEuroFilter* axis : {&x_, &y_, &z_}) axis->set_params(p);
    reset_after_us_ =
        1000 * (f.reset_after_ms() > 0 ? f.reset_after_ms() : kDefaultResetAfterMs);
    active_ = true;
  }
  if (!active_) return Status();

  double dt_s = kDefaultFrameS;
  if (timestamp_us != 0) {
    if (last_us_ != 0 && timestamp_us <= last_us_) {
      return InvalidArgument("timestamp_us " + std::to_string(timestamp_us) +
                             " is not after the previous one, " +
                             std::to_string(last_us_) + "; timestamps must increase");
    }
    if (last_us_ != 0) dt_s = static_cast<double>(timestamp_us - last_us_) * 1e-6;
    last_us_ = timestamp_us;
  }
  if (reset || dt_s * 1e6 > static_cast<double>(reset_after_us_)) {
    for (OneEuroFilter* axis : {&x_, &y_, &z_}) axis->Reset();
  }
  const double z = answer->z_mm();
  const double smoothed = z_.Filter(z, dt_s);
  answer->set_unfiltered_z_mm(z);
  answer->set_z_mm(smoothed);
  answer->set_x_mm(x_.Filter(answer->x_mm(), dt_s));
  answer->set_y_mm(y_.Filter(answer->y_mm(), dt_s));
  if (answer->confidence() > 0) {
    answer->set_z_lo_mm(answer->z_lo_mm() + smoothed - z);
    answer->set_z_hi_mm(answer->z_hi_mm() + smoothed - z);
  }
  answer->set_filtered(true);
  return Status();
}

}  // namespace luxpose::server
