#include "wire/verification.h"

#include <set>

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
    out->set_refusal_reason(a.refusal_reason);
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

void ToProto(const Verification& v,
             google::protobuf::RepeatedPtrField<v1::ReportVerification>* out) {
  std::set<int64_t> versions;
  for (const VerifiedAnswer& a : v.answers) {
    if (!versions.insert(a.version).second) continue;  // two aliases, one version
    v1::ReportVerification* p = out->Add();
    p->set_measured_at_us(v.measured_at_us);
    p->set_version(a.version);
    p->set_alias(a.alias);
    p->set_answered(a.answered);
    if (a.answered) p->set_z_error_mm(a.z_mm - v.true_z_mm);
    p->set_has_interval(a.answered && a.has_interval);
    p->set_covered(p->has_interval() && a.z_lo_mm <= v.true_z_mm &&
                   v.true_z_mm <= a.z_hi_mm);
  }
}

namespace {

void ToProto(const PairedSide& s, v1::PairedSide* p) {
  p->set_version(s.version);
  p->set_mae_mm(s.mae_mm);
  p->set_coverage(s.coverage);
  p->set_with_interval(static_cast<int64_t>(s.with_interval));
}

v1::CompareVerdict ToProto(PairedVerdict v) {
  switch (v) {
    case PairedVerdict::kTooFew:
      return v1::COMPARE_VERDICT_TOO_FEW;
    case PairedVerdict::kUndecided:
      return v1::COMPARE_VERDICT_UNDECIDED;
    case PairedVerdict::kCandidateBetter:
      return v1::COMPARE_VERDICT_CANDIDATE_BETTER;
    case PairedVerdict::kBaselineBetter:
      return v1::COMPARE_VERDICT_BASELINE_BETTER;
  }
  return v1::COMPARE_VERDICT_UNSPECIFIED;
}

}  // namespace

void ToProto(const PairedComparison& c, v1::CompareResponse* p) {
  ToProto(c.baseline, p->mutable_baseline());
  ToProto(c.candidate, p->mutable_candidate());
  p->set_verifications(static_cast<int64_t>(c.verifications));
  p->set_pairs(static_cast<int64_t>(c.pairs));
  p->set_mean_difference_mm(c.mean_difference_mm);
  p->set_difference_se_mm(c.difference_se_mm);
  p->set_difference_lo_mm(c.difference_lo_mm);
  p->set_difference_hi_mm(c.difference_hi_mm);
  p->set_candidate_closer(static_cast<int64_t>(c.candidate_closer));
  p->set_baseline_closer(static_cast<int64_t>(c.baseline_closer));
  p->set_ties(static_cast<int64_t>(c.ties));
  p->set_verdict(ToProto(c.verdict));
}

}  // namespace luxpose::wire
