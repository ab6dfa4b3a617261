#include "vision/tracker.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace luxpose::vision {

std::vector<MarkerTracker::Seen> MarkerTracker::SeenIn(const Detection& d,
                                                       cv::Size frame) {
  std::vector<Seen> out;
  for (const MarkerPose& m : d.markers) {
    std::vector<cv::Point2f> quad(m.corners, m.corners + 4);
    cv::Rect box = cv::boundingRect(quad);
    int margin = static_cast<int>(std::ceil(kMarginSides * m.side_px));
    box.x -= margin;
    box.y -= margin;
    box.width += 2 * margin;
    box.height += 2 * margin;
    out.push_back({m.id, box & cv::Rect(cv::Point(0, 0), frame)});
  }
  return out;
}

bool MarkerTracker::FoundAll(const std::vector<Seen>& seen, const Detection& d) {
  return std::all_of(seen.begin(), seen.end(), [&](const Seen& s) {
    return std::any_of(d.markers.begin(), d.markers.end(),
                       [&](const MarkerPose& m) { return m.id == s.id; });
  });
}

Result<Detection> MarkerTracker::Detect(const std::string& camera_id,
                                        const MarkerDetector& detector,
                                        const cv::Mat& gray) {
  std::vector<Seen> seen;
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++frames_;
    if (camera_id != camera_id_) {
      camera_id_ = camera_id;
      seen_.clear();
      flip_gate_ = FlipGate();
    }
    if (since_full_ < kFullSearchEvery) seen = seen_;
  }
  if (!seen.empty()) {
    std::vector<cv::Rect> windows;
    for (const Seen& s : seen) windows.push_back(s.window);
    LUXPOSE_ASSIGN_OR_RETURN(Detection d, detector.DetectIn(gray, windows));
    if (FoundAll(seen, d)) {
      std::lock_guard<std::mutex> lock(mu_);
      Remember(camera_id, d, gray.size());
      ++since_full_;
      return d;
    }
  }
  LUXPOSE_ASSIGN_OR_RETURN(Detection d, detector.Detect(gray));
  std::lock_guard<std::mutex> lock(mu_);
  ++full_searches_;
  Remember(camera_id, d, gray.size());
  since_full_ = 0;
  return d;
}

void MarkerTracker::Remember(const std::string& camera_id, Detection& d, cv::Size frame) {
  if (camera_id != camera_id_) return;  // the stream moved on to another camera
  seen_ = SeenIn(d, frame);
  flips_corrected_ += flip_gate_.Apply(d);
}

int MarkerTracker::flips_corrected() const {
  std::lock_guard<std::mutex> lock(mu_);
  return flips_corrected_;
}

int MarkerTracker::frames() const {
  std::lock_guard<std::mutex> lock(mu_);
  return frames_;
}

int MarkerTracker::full_searches() const {
  std::lock_guard<std::mutex> lock(mu_);
  return full_searches_;
}

}  // namespace luxpose::vision
