// AprilTagFinder: the corners and ids of one libapriltag family's tags in a gray frame.
//
// libapriltag's detector is not safe to share between threads, so the finder keeps a
// pool of them, one per concurrent Find, made on first need. Find is const and safe
// from many threads at once.
#pragma once

#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "common/status.h"
#include "vision/apriltag_family.h"
#include "vision/dictionary.h"

struct apriltag_detector;

namespace luxpose::vision {

// The detector's settings, as luxpose sets them (see docs/operations.md).
struct AprilTagSettings {
  // Quads are searched on a frame decimated by this factor; the edges are then refined
  // on the full frame (refine_edges), so corners keep full-resolution accuracy.
  float quad_decimate = 1;
  float quad_sigma = 0;
  bool refine_edges = true;
  double decode_sharpening = 0.25;
  // One thread per detection: the server runs detections of many frames at once.
  int threads = 1;
  // Bit errors corrected when decoding: libapriltag's default 2 where that keeps random
  // quads from decoding and the decode table small, fewer otherwise (see
  // DefaultAprilTagSettings).
  int bits_corrected = 2;
  // Decodes whose margin (how clearly the bits stood out, in grey levels) is lower are
  // dropped: a family with few codes matches random texture otherwise.
  double min_decision_margin = 0;
};

// The settings luxpose uses for `family` on frames `width` pixels wide.
AprilTagSettings DefaultAprilTagSettings(const Dictionary& family, int width);

// The decimation quads are searched at on a frame `width` pixels wide: 2 from 1280 px,
// else none; never more than libapriltag's own default (2), since every step of it
// loses small tags (on AprilTag's test photos: 46 of 47 tags at 1, 34 at 2, 20 at 3).
float QuadDecimateFor(int width);

struct TagCorners {
  int id = 0;
  // ArUco's corner order: top-left, top-right, bottom-right, bottom-left of the tag.
  std::vector<cv::Point2f> corners;
  double decision_margin = 0;
};

class AprilTagFinder {
 public:
  // INVALID_ARGUMENT for a family libapriltag does not ship.
  static Result<std::unique_ptr<AprilTagFinder>> Make(const std::string& family,
                                                      const AprilTagSettings& settings);
  ~AprilTagFinder();

  // Every tag of the family found in an 8-bit gray frame, quads searched at the
  // settings' decimation, or at `decimate` (1: full resolution).
  std::vector<TagCorners> Find(const cv::Mat& gray) const;
  std::vector<TagCorners> Find(const cv::Mat& gray, float decimate) const;

 private:
  struct Slot;
  AprilTagFinder(std::string family, const AprilTagSettings& settings);
  std::unique_ptr<Slot> Acquire() const;
  void Release(std::unique_ptr<Slot> slot) const;

  std::string family_;
  AprilTagSettings settings_;
  mutable std::mutex mu_;
  mutable std::vector<std::unique_ptr<Slot>> idle_;
};

}  // namespace luxpose::vision
