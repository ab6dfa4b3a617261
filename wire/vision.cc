#include "wire/vision.h"

namespace luxpose::wire {

vision::FrameView FromProto(const v1::Frame& p) {
  vision::FrameView f;
  if (p.has_raw()) {
    f.width = p.raw().width();
    f.height = p.raw().height();
    f.channels = p.raw().channels();
    f.pixels = p.raw().pixels();
  } else {
    f.encoded = p.encoded();
  }
  return f;
}

void ToProto(const vision::MarkerPose& m, v1::MarkerDetection* p) {
  p->set_id(m.id);
  p->set_x_mm(m.x_mm);
  p->set_y_mm(m.y_mm);
  p->set_z_mm(m.z_mm);
  p->set_rx(m.rvec[0]);
  p->set_ry(m.rvec[1]);
  p->set_rz(m.rvec[2]);
  p->set_reprojection_px(m.reprojection_px);
  p->set_ambiguity(m.ambiguity);
  p->set_side_px(m.side_px);
  p->set_tracked(m.tracked);
  p->set_flip_corrected(m.flip_corrected);
}

void ToProto(const vision::Detection& d, v1::DetectResponse* p) {
  for (const auto& m : d.markers) ToProto(m, p->add_markers());
  p->set_rejected_candidates(d.rejected_candidates);
  p->set_found(d.FirstTracked() != nullptr);
}

}  // namespace luxpose::wire
