#include "wire/prediction.h"

#include "wire/sample.h"
#include "wire/vision.h"

namespace luxpose::wire {

void ToProto(const Correction& c, int64_t version, const Measurement& measured,
             v1::Prediction* p) {
  p->set_x_mm(c.x_mm);
  p->set_y_mm(c.y_mm);
  p->set_z_mm(c.z_mm);
  ToProto(measured, p->mutable_measured());
  p->set_range(c.range);
  p->set_range_lux_lo(c.lux_lo);
  p->set_range_lux_hi(c.lux_hi);
  p->set_version(version);
  p->set_extrapolated(c.extrapolated);
  p->set_x_corrected(c.x_corrected);
  p->set_y_corrected(c.y_corrected);
  if (c.has_interval) {
    p->set_z_lo_mm(c.z_lo_mm);
    p->set_z_hi_mm(c.z_hi_mm);
    p->set_confidence(c.confidence);
    p->set_z_sd_mm(c.z_sd_mm);
  }
  if (c.has_x_interval) {
    p->set_x_lo_mm(c.x_lo_mm);
    p->set_x_hi_mm(c.x_hi_mm);
    p->set_x_sd_mm(c.x_sd_mm);
  }
  if (c.has_y_interval) {
    p->set_y_lo_mm(c.y_lo_mm);
    p->set_y_hi_mm(c.y_hi_mm);
    p->set_y_sd_mm(c.y_sd_mm);
  }
}

OneEuroSettings FromProto(const v1::OneEuroFilter& p) {
  return {p.min_cutoff_hz(), p.beta(), p.d_cutoff_hz(), p.reset_after_ms()};
}

void FailedToProto(const Status& s, v1::Prediction* p) {
  p->Clear();
  p->set_error_code(static_cast<int32_t>(s.code()));
  p->set_error_message(s.message());
  p->set_error_reason(s.reason());
}

void FailedToProto(const Status& s, v1::FramePredictResponse* p) {
  p->Clear();
  p->set_error_code(static_cast<int32_t>(s.code()));
  p->set_error_message(s.message());
  p->set_error_reason(s.reason());
}

void ToProto(const vision::MarkerPose& pose, const Correction& c, int64_t version,
             double lux, v1::MarkerPrediction* p) {
  ToProto(pose, p->mutable_detection());
  ToProto(c, version, {pose.x_mm, pose.y_mm, pose.z_mm, lux}, p->mutable_prediction());
}

}  // namespace luxpose::wire
