// MarkerTracker: detection for a video stream. A full search of a 1080p frame costs tens
// of milliseconds, but from one frame to the next a marker moves little: the tracker
// searches first around where each marker was last seen (a window of the marker's
// bounding box grown by kMarginSides of its side each way, for motion), and falls back
// to a full search whenever a marker seen last time is not found there, when nothing
// was seen, and every kFullSearchEvery frames (so that a marker entering the view is
// found within that many frames).
//
// Each frame's poses then pass the stream's FlipGate, which keeps an ambiguous marker's
// orientation continuous with the last frame.
//
// One per stream. Thread-safe: a stream's frames may be detected in parallel, each
// searching around the last markers any finished frame saw.
#pragma once

#include <mutex>
#include <string>
#include <vector>

#include "vision/detector.h"
#include "vision/flip_gate.h"

namespace luxpose::vision {

class MarkerTracker {
 public:
  static constexpr double kMarginSides = 1.0;
  static constexpr int kFullSearchEvery = 30;

  // Detects in `gray` with the camera's `detector`. `camera_id` names the camera: a
  // stream that moves to another camera starts again with a full search.
  Result<Detection> Detect(const std::string& camera_id, const MarkerDetector& detector,
                           const cv::Mat& gray);

  // Frames detected, and of those how many needed a full search.
  int frames() const;
  int full_searches() const;
  // Markers whose pose FlipGate switched to IPPE's other solution.
  int flips_corrected() const;

 private:
  struct Seen {
    int id = 0;
    cv::Rect window;
  };
  static std::vector<Seen> SeenIn(const Detection& d, cv::Size frame);
  static bool FoundAll(const std::vector<Seen>& seen, const Detection& d);
  // Under mu_: remembers where `d`'s markers are and gates their flips.
  void Remember(const std::string& camera_id, Detection& d, cv::Size frame);

  mutable std::mutex mu_;
  std::string camera_id_;
  std::vector<Seen> seen_;
  int since_full_ = 0;
  int frames_ = 0, full_searches_ = 0, flips_corrected_ = 0;
  FlipGate flip_gate_;
};

}  // namespace luxpose::vision
