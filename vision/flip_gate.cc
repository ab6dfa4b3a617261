#include "vision/flip_gate.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace luxpose::vision {

double FlipGate::AngleDeg(const double a[3], const double b[3]) {
  cv::Matx33d ra, rb;
  cv::Rodrigues(cv::Vec3d(a[0], a[1], a[2]), ra);
  cv::Rodrigues(cv::Vec3d(b[0], b[1], b[2]), rb);
  cv::Matx33d rel = ra.t() * rb;
  double c = std::clamp((cv::trace(rel) - 1) / 2, -1.0, 1.0);
  return std::acos(c) * 180 / CV_PI;
}

int FlipGate::Apply(Detection& d) {
  std::map<int, cv::Vec3d> now;
  int switched = 0;
  for (MarkerPose& m : d.markers) {
    auto last = last_.find(m.id);
    if (last != last_.end() && m.other && m.ambiguity >= kAmbiguous) {
      const double* prev = last->second.val;
      if (AngleDeg(m.other->rvec, prev) < AngleDeg(m.rvec, prev)) {
        m.SwapSolutions();
        m.flip_corrected = true;
        ++switched;
      }
    }
    now[m.id] = cv::Vec3d(m.rvec[0], m.rvec[1], m.rvec[2]);
  }
  last_ = std::move(now);
  return switched;
}

}  // namespace luxpose::vision
