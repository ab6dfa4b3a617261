// MarkerDetector: finds a camera's markers in a gray frame and estimates each one's pose
// in the camera frame. ArUco dictionaries are found by OpenCV 4.6's contrib aruco,
// AprilTag families by libapriltag; the pose of either is IPPE square's.
//
// Immutable after Make; Detect is const and safe from many threads at once.
#pragma once

#include <memory>
#include <opencv2/aruco.hpp>
#include <vector>

#include "common/status.h"
#include "model/camera.h"
#include "vision/apriltag_finder.h"
#include "vision/dictionary.h"

namespace luxpose::vision {

struct MarkerPose {
  int id = 0;
  double x_mm = 0, y_mm = 0, z_mm = 0;  // marker centre, camera frame
  double rvec[3] = {0, 0, 0};           // Rodrigues, rad
  double reprojection_px = 0;           // RMS, chosen pose
  double ambiguity = 0;                 // best / second-best reprojection error, 0..1
  double side_px = 0;                   // mean side length in the image
  bool tracked = false;                 // the camera tracks this id
  cv::Point2f corners[4];               // in the frame, ArUco's order
};

struct Detection {
  std::vector<MarkerPose> markers;  // ordered by id
  int rejected_candidates = 0;
  // The tracked marker with the lowest id, or null when none was found.
  const MarkerPose* FirstTracked() const;
};

class MarkerDetector {
 public:
  // INVALID_ARGUMENT for an unknown dictionary or bad intrinsics.
  static Result<std::shared_ptr<const MarkerDetector>> Make(const VisionConfig& config);

  // INVALID_ARGUMENT when the frame's size is not the one the intrinsics hold for.
  //
  // Corners are refined to subpixel accuracy on the full frame, from a line fitted along
  // each of the four edges (see edge_refine.h). Classic ArUco detection
  // costs grow fast with frame size, so for a camera that lists the ids it tracks,
  // frames at least kDownscaleWidth wide are first searched at half resolution, and
  // then at full resolution only in a window around each marker of at least
  // kMinHalfSidePx found there: the corners are those of a full-resolution search, at a
  // fraction of its cost. Unless that finds every listed id, and always for a camera
  // that tracks any marker, the whole frame is searched: a small marker beside a big
  // one is never left out. (With every listed id found, smaller untracked markers may
  // be.) AprilTag frames go to libapriltag whole (see AprilTagSettings).
  Result<Detection> Detect(const cv::Mat& gray) const;

  // The same, searching only inside `regions` of the frame (clipped to it): for a video
  // stream, around where the markers were in an earlier frame (see MarkerTracker).
  // Corners are refined and checked on the whole frame as in Detect.
  Result<Detection> DetectIn(const cv::Mat& gray,
                             const std::vector<cv::Rect>& regions) const;

  static constexpr int kDownscaleWidth = 1280;
  static constexpr double kMinHalfSidePx = 24;
  // Corner refinement along the edges: how far across an edge to search, in marker
  // cells, and how many passes (measured on rig runs: see docs/operations.md).
  static constexpr double kEdgeReachCells = 0.3;
  static constexpr int kEdgePasses = 3;

  const VisionConfig& config() const { return config_; }

 private:
  explicit MarkerDetector(const VisionConfig& config) : config_(config) {}
  // Quads of the dictionary found in a frame, before refinement and checks.
  struct Candidates {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    int rejected = 0;
  };
  Status CheckFrameSize(const cv::Mat& gray) const;
  void FindAprilTags(const cv::Mat& gray, cv::Point offset, Candidates& found) const;
  // Refines, checks and estimates the pose of every candidate.
  Detection Finish(const cv::Mat& gray, Candidates& found) const;
  void FindArucoMarkers(const cv::Mat& gray,
                        std::vector<std::vector<cv::Point2f>>& corners,
                        std::vector<int>& ids, int& rejected) const;
  // Candidates of the dictionary in `image`, corners in `image`'s pixels.
  void FindMarkers(const cv::Mat& image,
                   const cv::Ptr<cv::aruco::DetectorParameters>& params,
                   std::vector<std::vector<cv::Point2f>>& corners, std::vector<int>& ids,
                   int& rejected) const;
  // Searches a half-resolution copy, then the full frame only around each marker found
  // there; false when no tracked marker turned up that way.
  bool FindAroundHalfResolution(const cv::Mat& gray,
                                std::vector<std::vector<cv::Point2f>>& corners,
                                std::vector<int>& ids, int& rejected) const;
  bool IsTracked(int id) const;
  static double SidePx(const std::vector<cv::Point2f>& corners);
  void RefineCorners(const cv::Mat& gray, std::vector<cv::Point2f>& corners) const;
  Detection Estimate(const std::vector<std::vector<cv::Point2f>>& corners,
                     const std::vector<int>& ids, int rejected) const;

  VisionConfig config_;
  Dictionary spec_;
  std::unique_ptr<AprilTagFinder> apriltag_;   // AprilTag families only
  cv::Ptr<cv::aruco::Dictionary> dictionary_;  // ArUco dictionaries only
  cv::Ptr<cv::aruco::DetectorParameters> params_;
  cv::Mat camera_matrix_;
  cv::Mat distortion_;
  std::vector<cv::Point3d> object_points_;
};

}  // namespace luxpose::vision
