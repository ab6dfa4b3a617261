#include "wire/sample.h"

namespace luxpose::wire {

Measurement FromProto(const v1::Measurement& p) {
  return {p.x_mm(), p.y_mm(), p.z_mm(), p.lux()};
}

void ToProto(const Measurement& m, v1::Measurement* p) {
  p->set_x_mm(m.x_mm);
  p->set_y_mm(m.y_mm);
  p->set_z_mm(m.z_mm);
  p->set_lux(m.lux);
}

Sample FromProto(const v1::Sample& p) {
  Sample s;
  s.measured = {p.measured_x_mm(), p.measured_y_mm(), p.measured_z_mm(), p.lux()};
  s.true_x_mm = p.true_x_mm();
  s.true_y_mm = p.true_y_mm();
  s.true_z_mm = p.true_z_mm();
  if (p.has_stop()) s.stop = p.stop();
  return s;
}

void ToProto(const Sample& s, v1::Sample* p) {
  p->set_measured_x_mm(s.measured.x_mm);
  p->set_measured_y_mm(s.measured.y_mm);
  p->set_measured_z_mm(s.measured.z_mm);
  p->set_lux(s.measured.lux);
  p->set_true_x_mm(s.true_x_mm);
  p->set_true_y_mm(s.true_y_mm);
  p->set_true_z_mm(s.true_z_mm);
  if (s.stop) p->set_stop(*s.stop);
}

void ToProto(const SampleProblem& problem, v1::SampleError* p) {
  p->set_row(static_cast<int64_t>(problem.row));
  p->set_field(problem.error.field);
  p->set_reason(problem.error.reason);
  p->set_source(problem.source);
}

void ToProto(const DetectedStop& stop, v1::StopDetection* p) {
  const Sample& s = stop.sample;
  p->set_row(static_cast<int64_t>(stop.row));
  p->set_frames(s.detection->frames);
  p->set_frames_used(s.detection->frames_used);
  p->set_frames_found(s.detection->frames_found);
  p->set_measured_x_mm(s.measured.x_mm);
  p->set_measured_y_mm(s.measured.y_mm);
  p->set_measured_z_mm(s.measured.z_mm);
  p->set_z_spread_mm(s.detection->z_spread_mm);
  p->set_reprojection_px(s.detection->reprojection_px);
  p->set_ambiguity(s.detection->ambiguity);
  p->set_frames_outliers(s.detection->frames_outliers);
  p->set_source(stop.source);
}

}  // namespace luxpose::wire
