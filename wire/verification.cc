#include "wire/verification.h"

#include "wire/prediction.h"
#include "wire/sample.h"

namespace luxpose::wire {

Verification FromProto(const v1::VerifyRequest& req) {
  Verification v;
  v.camera_id = req.camera_id();
  v.measured = FromProto(req.measurement());
  v.true_z_mm = req.true_z_mm();
  if (req.has_true_x_mm()) v.true_x_mm = req.true_x_mm();
  if (req.has_true_y_mm()) v.true_y_mm = req.true_y_mm();
  v.measured_at_us = req.timestamp_us();
  return v;
}

void ToProto(const Verification& v, const std::vector<std::optional<Correction>>& c,
             v1::VerifyResponse* p) {
  p->set_verification_id(v.id);
  p->set_measured_at_us(v.measured_at_us);
  for (size_t i = 0; i < v.answers.size(); ++i) {
    const VerifiedAnswer& a = v.answers[i];
    v1::VerifyAnswer* out = p->add_answers();
    out->set_alias(a.alias);
    out->set_version(a.version);
    out->set_answered(a.answered);
    out->set_refusal(a.refusal);
    if (!a.answered || i >= c.size() || !c[i]) continue;
    ToProto(*c[i], a.version, v.measured, out->mutable_prediction());
    out->set_z_error_mm(a.z_mm - v.true_z_mm);
    out->set_covered(a.has_interval && a.z_lo_mm <= v.true_z_mm &&
                     v.true_z_mm <= a.z_hi_mm);
    if (v.true_x_mm) out->set_x_error_mm(a.x_mm - *v.true_x_mm);
    if (v.true_y_mm) out->set_y_error_mm(a.y_mm - *v.true_y_mm);
  }
}

void ToProto(const VersionDrift& d, v1::VersionDrift* p) {
  p->set_version(d.version);
  p->set_alias(d.alias);
  p->set_verifications(static_cast<int64_t>(d.verifications));
  p->set_answered(static_cast<int64_t>(d.answered));
  p->set_live_mae_mm(d.live_mae_mm);
  p->set_nested_mae_mm(d.nested_mae_mm);
  p->set_live_to_nested(d.live_to_nested);
  p->set_live_coverage(d.live_coverage);
  p->set_with_interval(static_cast<int64_t>(d.with_interval));
  p->set_lux_min(d.verified.lux_min);
  p->set_lux_max(d.verified.lux_max);
  p->set_z_min_mm(d.verified.z_min_mm);
  p->set_z_max_mm(d.verified.z_max_mm);
  p->set_trained_lux_min(d.trained.lux_min);
  p->set_trained_lux_max(d.trained.lux_max);
  p->set_trained_z_min_mm(d.trained.z_min_mm);
  p->set_trained_z_max_mm(d.trained.z_max_mm);
  p->set_outside_lux(static_cast<int64_t>(d.outside_lux));
  p->set_first_at_us(d.first_at_us);
  p->set_last_at_us(d.last_at_us);
}

}  // namespace luxpose::wire
