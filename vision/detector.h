// MarkerDetector: finds a camera's markers in a gray frame and estimates each one's pose
// in the camera frame. ArUco dictionaries are found by SearchAruco (OpenCV 4.6's
// detectMarkers step for step, at less cost: aruco_search.h), AprilTag families by
// libapriltag; the pose of either is IPPE square's.
//
// Immutable after Make; Detect is const and safe from many threads at once.
#pragma once

#include <memory>
#include <opencv2/aruco.hpp>
#include <optional>
#include <vector>

#include "common/status.h"
#include "model/camera.h"
#include "vision/apriltag_finder.h"
#include "vision/dictionary.h"
#include "vision/lens.h"

namespace luxpose::vision {

// One of the two poses IPPE square finds for a planar marker.
struct PoseSolution {
  double x_mm = 0, y_mm = 0, z_mm = 0;  // marker centre, camera frame
  double rvec[3] = {0, 0, 0};           // Rodrigues, rad
  double reprojection_px = 0;           // RMS
};

struct MarkerPose {
  int id = 0;
  double x_mm = 0, y_mm = 0, z_mm = 0;  // marker centre, camera frame
  double rvec[3] = {0, 0, 0};           // Rodrigues, rad
  double reprojection_px = 0;           // RMS, chosen pose
  double ambiguity = 0;                 // best / second-best reprojection error, 0..1
  double side_px = 0;                   // mean side length in the image
  bool tracked = false;                 // the camera tracks this id
  cv::Point2f corners[4];               // in the frame, ArUco's order
  // The other solution, when there was one (see FlipGate).
  std::optional<PoseSolution> other;
  // The other solution was taken, to stay continuous with the stream's last frame.
  bool flip_corrected = false;

  // Exchanges the chosen pose with `other` (which must be set).
  void SwapSolutions();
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

  // INVALID_ARGUMENT when the frame's aspect ratio is not the one the intrinsics hold
  // for; a frame of another size with that aspect is measured through the camera
  // matrix scaled to it (see IntrinsicsForSize). Intrinsics without an image size take
  // any frame as it is.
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
  Result<Lens> LensFor(const cv::Mat& gray) const;
  // Tags in `gray` (a frame, or a region of one at `offset`), quads searched at the
  // decimation its width takes.
  void FindAprilTags(const cv::Mat& gray, cv::Point offset, Candidates& found,
                     std::optional<float> decimate = std::nullopt) const;
  // The whole frame; again at full resolution when a listed id was not found (small
  // tags vanish in a decimated frame).
  void FindAprilTagsInFrame(const cv::Mat& gray, Candidates& found) const;
  // Every id the camera lists is among `found` (true when it lists none).
  bool FoundEveryListedId(const Candidates& found) const;
  // Refines, checks and estimates the pose of every candidate.
  Detection Finish(const cv::Mat& gray, const Lens& lens, Candidates& found) const;
  void FindArucoMarkers(const cv::Mat& gray, Candidates& found) const;
  // Candidates of the dictionary in `image`, corners in `image`'s pixels.
  void FindMarkers(const cv::Mat& image,
                   const cv::Ptr<cv::aruco::DetectorParameters>& params,
                   std::vector<std::vector<cv::Point2f>>& corners, std::vector<int>& ids,
                   int& rejected) const;
  // Adds the candidates inside `window` of the frame, corners in the frame's pixels.
  void FindInWindow(const cv::Mat& gray, const cv::Rect& window, Candidates& found) const;
  // Searches a half-resolution copy, then the full frame only around each marker found
  // there; false unless every listed id turned up that way.
  bool FindAroundHalfResolution(const cv::Mat& gray, Candidates& found) const;
  bool IsTracked(int id) const;
  static double SidePx(const std::vector<cv::Point2f>& corners);
  // Refines a candidate's corners along its edges, or else in a corner window, and
  // checks its border on them: false when no refinement shows a marker's border.
  bool RefineAndCheckBorder(const cv::Mat& gray, std::vector<cv::Point2f>& corners) const;
  void RefineInWindow(const cv::Mat& gray, std::vector<cv::Point2f>& corners) const;
  // Corners from lines fitted along the four edges; false (corners unchanged) when
  // some edge shows no clear step.
  bool RefineAlongEdges(const cv::Mat& gray, std::vector<cv::Point2f>& corners) const;
  // The better of IPPE's n solutions into `m`, the other (n = 2) as m.other.
  static void SetSolutions(const std::vector<cv::Mat>& rvecs,
                           const std::vector<cv::Mat>& tvecs, cv::Mat errors, int n,
                           MarkerPose& m);
  Detection Estimate(const Lens& lens,
                     const std::vector<std::vector<cv::Point2f>>& corners,
                     const std::vector<int>& ids, int rejected) const;

  VisionConfig config_;
  Dictionary spec_;
  std::unique_ptr<AprilTagFinder> apriltag_;   // AprilTag families only
  cv::Ptr<cv::aruco::Dictionary> dictionary_;  // ArUco dictionaries only
  cv::Ptr<cv::aruco::DetectorParameters> params_;
  Lens lens_;  // for frames of the intrinsics' own size
  std::vector<cv::Point3d> object_points_;
};

}  // namespace luxpose::vision
