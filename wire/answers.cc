#include "wire/answers.h"

#include <algorithm>

#include "wire/camera.h"
#include "wire/extrinsics.h"
#include "wire/limits.h"
#include "wire/model_version.h"
#include "wire/prediction.h"
#include "wire/sample.h"
#include "wire/verification.h"
#include "wire/vision.h"

namespace luxpose::wire {

void ToProto(const CameraView& v, v1::Camera* p) {
  ToProto(v.camera, v.serving_version, v.aliases, p);
}

void ToProto(const UploadOutcome& out, v1::UploadRunResponse* p) {
  p->set_run_id(out.run.id);
  p->set_accepted(static_cast<int64_t>(out.accepted));
  p->set_rejected(static_cast<int64_t>(out.rejected));
  p->set_replayed(out.replayed);
  for (const auto& problem : out.problems) ToProto(problem, p->add_errors());
  for (const DetectedStop& stop : out.detected) ToProto(stop, p->add_detections());
  for (const std::string& w : out.warnings) p->add_warnings(w);
}

void ToProto(const PredictOutcome& o, const Measurement& measured, v1::Prediction* p) {
  ToProto(o.correction, o.version, measured, p);
  if (o.filtered) {
    p->set_filtered(true);
    p->set_unfiltered_z_mm(o.unfiltered_z_mm);
  }
  if (o.extrinsics) AddRobotFrame(*o.extrinsics, p);
}

void ToProto(const FramePrediction& f, double lux, v1::FramePredictResponse* p) {
  for (const MarkerCorrection& m : f.markers) {
    v1::MarkerPrediction* marker = p->add_markers();
    ToProto(m.pose, marker->mutable_detection());
    ToProto(m.outcome, {m.pose.x_mm, m.pose.y_mm, m.pose.z_mm, lux},
            marker->mutable_prediction());
  }
  p->set_rejected_candidates(f.rejected_candidates);
  p->set_found(!f.markers.empty());
}

void ToProto(const CalibrationReport& r, const std::map<std::string, int64_t>& aliases,
             v1::ReportResponse* p) {
  const ModelVersion& m = *r.model;
  ToProto(m, aliases, p->mutable_model());
  for (double b : r.fixed_boundaries) p->add_fixed_boundaries_lux(b);
  const double confidence =
      m.interval.confidence > 0 ? m.interval.confidence : kDefaultConfidence;
  const size_t n = r.samples.size();
  const size_t stride = (n + kMaxReportSamples - 1) / kMaxReportSamples;
  p->set_samples_total(static_cast<int64_t>(n));
  for (size_t i = 0; i < n; i += std::max<size_t>(stride, 1)) {
    ToProto(r.samples[i], r.trace, i, m.interval, confidence, p->add_samples());
  }
  for (const Verification& v : r.verifications) ToProto(v, p->mutable_verifications());
  ToProto(m.camera_id, r.extrinsics, p->mutable_extrinsics());
}

void ToProto(const VerifyOutcome& o, v1::VerifyResponse* p) {
  ToProto(o.stored, o.corrections, p);
  if (!o.extrinsics) return;
  for (v1::VerifyAnswer& a : *p->mutable_answers())
    if (a.has_prediction()) AddRobotFrame(*o.extrinsics, a.mutable_prediction());
}

void ToProto(const std::string& camera_id, const DriftReport& r, v1::DriftResponse* p) {
  p->set_camera_id(camera_id);
  for (const VersionDrift& d : r.versions) ToProto(d, p->add_versions());
  p->set_verifications(static_cast<int64_t>(r.verifications));
}

void ToProto(const std::string& camera_id, const CompareReport& r,
             v1::CompareResponse* p) {
  p->set_camera_id(camera_id);
  ToProto(r.paired, p);
  p->mutable_baseline()->set_alias(r.baseline_alias);
  p->mutable_baseline()->set_nested_mae_mm(r.baseline_nested_mae_mm);
  p->mutable_candidate()->set_alias(r.candidate_alias);
  p->mutable_candidate()->set_nested_mae_mm(r.candidate_nested_mae_mm);
}

void ToProto(const std::string& camera_id, const std::optional<Extrinsics>& e,
             v1::ExtrinsicsResponse* p) {
  p->set_camera_id(camera_id);
  if (!e) return;
  ToProto(*e, p->mutable_extrinsics());
  for (double r : e->residuals_mm) p->add_residuals_mm(r);
}

void ToProto(const std::string& camera_id, const std::vector<ExtrinsicsChange>& history,
             v1::ExtrinsicsHistory* p) {
  p->set_camera_id(camera_id);
  for (const ExtrinsicsChange& c : history) {
    ToProto(c, p->add_changes());
    if (!c.rolled_back) p->set_current_id(c.cleared ? 0 : c.id);
  }
}

}  // namespace luxpose::wire
