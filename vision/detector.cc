#include "vision/detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "vision/aruco_search.h"
#include "vision/border_check.h"
#include "vision/dictionary.h"
#include "vision/edge_refine.h"

namespace luxpose::vision {

void MarkerPose::SwapSolutions() {
  PoseSolution chosen{x_mm, y_mm, z_mm, {rvec[0], rvec[1], rvec[2]}, reprojection_px};
  x_mm = other->x_mm;
  y_mm = other->y_mm;
  z_mm = other->z_mm;
  for (int k = 0; k < 3; ++k) rvec[k] = other->rvec[k];
  reprojection_px = other->reprojection_px;
  other = chosen;
}

const MarkerPose* Detection::FirstTracked() const {
  for (const MarkerPose& m : markers) {
    if (m.tracked) return &m;
  }
  return nullptr;
}

Result<std::shared_ptr<const MarkerDetector>> MarkerDetector::Make(
    const VisionConfig& config) {
  LUXPOSE_RETURN_IF_ERROR(ValidateVisionConfig(config));
  LUXPOSE_RETURN_IF_ERROR(CheckMarkerSpec(config.marker));
  LUXPOSE_ASSIGN_OR_RETURN(Dictionary spec, FindDictionary(config.marker.dictionary));

  std::shared_ptr<MarkerDetector> d(new MarkerDetector(config));
  d->spec_ = spec;
  if (spec.apriltag) {
    AprilTagSettings settings = DefaultAprilTagSettings(spec, config.intrinsics.width);
    LUXPOSE_ASSIGN_OR_RETURN(d->apriltag_, AprilTagFinder::Make(spec.family, settings));
  } else {
    d->dictionary_ = cv::aruco::getPredefinedDictionary(spec.aruco_id);
  }
  d->params_ = cv::aruco::DetectorParameters::create();
  // Corners are refined by RefineAndCheckBorder, along the edges.
  d->params_->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
  // The default 0.05 loses a printed marker whose narrow white quiet zone sits on a
  // darker part: the zone's outer edge and the marker border are two nested candidates
  // "too close" to each other, and the wrong one survives.
  d->params_->minMarkerDistanceRate = 0.01;

  d->lens_ = Lens::Of(config.intrinsics);
  // The corner order of SOLVEPNP_IPPE_SQUARE, which is also ArUco's: top-left,
  // top-right, bottom-right, bottom-left, in the marker's own frame (mm).
  double h = config.marker.side_mm / 2;
  d->object_points_ = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  return std::shared_ptr<const MarkerDetector>(std::move(d));
}

void MarkerDetector::FindMarkers(const cv::Mat& image,
                                 const cv::Ptr<cv::aruco::DetectorParameters>& params,
                                 std::vector<std::vector<cv::Point2f>>& corners,
                                 std::vector<int>& ids, int& rejected) const {
  ArucoFound found = SearchAruco(image, *dictionary_, *params);
  corners = std::move(found.corners);
  ids = std::move(found.ids);
  rejected = static_cast<int>(found.rejected.size());
}

Result<Lens> MarkerDetector::LensFor(const cv::Mat& gray) const {
  const Intrinsics& in = config_.intrinsics;
  if (!in.HasImageSize() || (gray.cols == in.width && gray.rows == in.height))
    return lens_;
  return Lens::ForFrame(in, gray.size());
}

Result<Detection> MarkerDetector::Detect(const cv::Mat& gray) const {
  LUXPOSE_ASSIGN_OR_RETURN(Lens lens, LensFor(gray));
  Candidates found;
  if (apriltag_) {
    FindAprilTagsInFrame(gray, found);
  } else {
    FindArucoMarkers(gray, found);
  }
  return Finish(gray, lens, found);
}

Result<Detection> MarkerDetector::DetectIn(const cv::Mat& gray,
                                           const std::vector<cv::Rect>& regions) const {
  LUXPOSE_ASSIGN_OR_RETURN(Lens lens, LensFor(gray));
  Candidates found;
  const cv::Rect frame(0, 0, gray.cols, gray.rows);
  for (cv::Rect region : regions) {
    region &= frame;
    if (region.area() == 0) continue;
    if (apriltag_) {
      FindAprilTags(gray(region), region.tl(), found);
      continue;
    }
    FindInWindow(gray, region, found);
  }
  return Finish(gray, lens, found);
}

void MarkerDetector::FindInWindow(const cv::Mat& gray, const cv::Rect& window,
                                  Candidates& found) const {
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  int rejected = 0;
  FindMarkers(gray(window), params_, corners, ids, rejected);
  found.rejected += rejected;
  for (size_t k = 0; k < ids.size(); ++k) {
    for (auto& p : corners[k]) p += cv::Point2f(window.tl());
    found.corners.push_back(std::move(corners[k]));
    found.ids.push_back(ids[k]);
  }
}

void MarkerDetector::FindAprilTags(const cv::Mat& gray, cv::Point offset,
                                   Candidates& found,
                                   std::optional<float> decimate) const {
  for (TagCorners& tag :
       apriltag_->Find(gray, decimate.value_or(QuadDecimateFor(gray.cols)))) {
    for (auto& p : tag.corners) p += cv::Point2f(offset);
    found.corners.push_back(std::move(tag.corners));
    found.ids.push_back(tag.id);
  }
}

void MarkerDetector::FindAprilTagsInFrame(const cv::Mat& gray, Candidates& found) const {
  FindAprilTags(gray, cv::Point(0, 0), found);
  if (QuadDecimateFor(gray.cols) <= 1 || FoundEveryListedId(found)) return;
  found = Candidates{};
  FindAprilTags(gray, cv::Point(0, 0), found, 1.0f);
}

bool MarkerDetector::FoundEveryListedId(const Candidates& found) const {
  const auto& wanted = config_.marker.ids;
  return std::all_of(wanted.begin(), wanted.end(), [&](int id) {
    return std::find(found.ids.begin(), found.ids.end(), id) != found.ids.end();
  });
}

Detection MarkerDetector::Finish(const cv::Mat& gray, const Lens& lens,
                                 Candidates& found) const {
  if (apriltag_) {
    // libapriltag's own edges (refine_edges) sit 0.03-0.08 px inwards: each is
    // fitted again along its whole length, as an ArUco marker's. A corner window would
    // only move the corners off the edges' intersection, so a tag whose edges cannot
    // all be fitted (cut by the frame's border) keeps libapriltag's corners.
    for (auto& corners : found.corners) RefineAlongEdges(gray, corners);
    return Estimate(lens, found.corners, found.ids, found.rejected);
  }
  std::vector<std::vector<cv::Point2f>> kept;
  std::vector<int> kept_ids;
  for (size_t i = 0; i < found.ids.size(); ++i) {
    if (!RefineAndCheckBorder(gray, found.corners[i])) {
      ++found.rejected;
      continue;
    }
    kept.push_back(std::move(found.corners[i]));
    kept_ids.push_back(found.ids[i]);
  }
  return Estimate(lens, kept, kept_ids, found.rejected);
}

void MarkerDetector::FindArucoMarkers(const cv::Mat& gray, Candidates& found) const {
  if (gray.cols >= kDownscaleWidth && !config_.marker.ids.empty() &&
      FindAroundHalfResolution(gray, found)) {
    return;
  }
  found = Candidates{};
  FindMarkers(gray, params_, found.corners, found.ids, found.rejected);
}

bool MarkerDetector::FindAroundHalfResolution(const cv::Mat& gray,
                                              Candidates& found) const {
  cv::Mat half;
  cv::resize(gray, half, cv::Size(gray.cols / 2, gray.rows / 2), 0, 0, cv::INTER_AREA);
  Candidates coarse;
  FindMarkers(half, params_, coarse.corners, coarse.ids, coarse.rejected);
  found.rejected = coarse.rejected;
  const cv::Rect frame(0, 0, gray.cols, gray.rows);
  for (const auto& quad : coarse.corners) {
    double side = SidePx(quad);
    if (side < kMinHalfSidePx) continue;
    // The same search at full resolution, in a window of one marker side around it.
    cv::Rect box = cv::boundingRect(quad);
    int margin = static_cast<int>(side);
    cv::Rect roi(2 * (box.x - margin), 2 * (box.y - margin), 2 * (box.width + 2 * margin),
                 2 * (box.height + 2 * margin));
    int rejected = found.rejected;
    FindInWindow(gray, roi & frame, found);
    found.rejected = rejected;  // the coarse search's count stands for the frame
  }
  return FoundEveryListedId(found);
}

bool MarkerDetector::IsTracked(int id) const {
  const auto& tracked = config_.marker.ids;
  return tracked.empty() ||
         std::find(tracked.begin(), tracked.end(), id) != tracked.end();
}

double MarkerDetector::SidePx(const std::vector<cv::Point2f>& c) {
  double side = 0;
  for (int k = 0; k < 4; ++k) side += cv::norm(c[k] - c[(k + 1) % 4]) / 4;
  return side;
}

bool MarkerDetector::RefineAlongEdges(const cv::Mat& gray,
                                      std::vector<cv::Point2f>& corners) const {
  // Every search stays well inside one cell of the marker: a wider one reaches the next
  // edge (a bit's, or a narrow quiet zone's outer one) and pulls the corner there.
  double cell_px = SidePx(corners) / spec_.border_cells;
  double reach = std::clamp(kEdgeReachCells * cell_px, 1.5, 6.0);
  if (!RefineCornersFromEdges(gray, corners, reach)) return false;
  // Each pass searches across the edges the last one found: a search window centred
  // on the edge sees the whole of a blurred step, not one side of it.
  for (int pass = 1; pass < kEdgePasses; ++pass) {
    if (!RefineCornersFromEdges(gray, corners, reach)) break;
  }
  return true;
}

bool MarkerDetector::RefineAndCheckBorder(const cv::Mat& gray,
                                          std::vector<cv::Point2f>& corners) const {
  const std::vector<cv::Point2f> found = corners;
  if (RefineAlongEdges(gray, corners) &&
      HasMarkerBorder(gray, corners, spec_.border_cells)) {
    return true;
  }
  // No clear step on some side (a marker cut by the frame's border, or too faint), or
  // a bit's edge taken for the border's (a marker turned so far that a cell is two
  // pixels across): the corner window, from the corners as found.
  corners = found;
  RefineInWindow(gray, corners);
  return HasMarkerBorder(gray, corners, spec_.border_cells);
}

void MarkerDetector::RefineInWindow(const cv::Mat& gray,
                                    std::vector<cv::Point2f>& corners) const {
  double cell_px = SidePx(corners) / spec_.border_cells;
  int half =
      std::clamp(static_cast<int>(0.4 * cell_px), 2, params_->cornerRefinementWinSize);
  cv::cornerSubPix(gray, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::MAX_ITER | cv::TermCriteria::EPS,
                                    params_->cornerRefinementMaxIterations,
                                    params_->cornerRefinementMinAccuracy));
}

namespace {

PoseSolution SolutionOf(const cv::Mat& rvec, const cv::Mat& tvec, double error) {
  cv::Mat t, r;
  tvec.convertTo(t, CV_64F);
  rvec.convertTo(r, CV_64F);
  PoseSolution s{t.at<double>(0), t.at<double>(1), t.at<double>(2)};
  for (int k = 0; k < 3; ++k) s.rvec[k] = r.at<double>(k);
  s.reprojection_px = error;
  return s;
}

}  // namespace

void MarkerDetector::SetSolutions(const std::vector<cv::Mat>& rvecs,
                                  const std::vector<cv::Mat>& tvecs, cv::Mat errors,
                                  int n, MarkerPose& m) {
  errors.convertTo(errors, CV_64F);
  int best = 0;
  for (int k = 1; k < n; ++k) {
    if (errors.at<double>(k) < errors.at<double>(best)) best = k;
  }
  PoseSolution chosen = SolutionOf(rvecs[best], tvecs[best], errors.at<double>(best));
  m.x_mm = chosen.x_mm;
  m.y_mm = chosen.y_mm;
  m.z_mm = chosen.z_mm;
  for (int k = 0; k < 3; ++k) m.rvec[k] = chosen.rvec[k];
  m.reprojection_px = chosen.reprojection_px;
  if (n < 2) return;
  int second = best == 0 ? 1 : 0;
  m.other = SolutionOf(rvecs[second], tvecs[second], errors.at<double>(second));
  double other = m.other->reprojection_px;
  m.ambiguity = other > 0 ? m.reprojection_px / other : 1.0;
}

Detection MarkerDetector::Estimate(const Lens& lens,
                                   const std::vector<std::vector<cv::Point2f>>& corners,
                                   const std::vector<int>& ids, int rejected) const {
  Detection out;
  out.rejected_candidates = rejected;
  std::vector<cv::Point2d> centres;  // image centre of each marker kept
  for (size_t i = 0; i < ids.size(); ++i) {
    std::vector<cv::Point2d> image_points(corners[i].begin(), corners[i].end());
    std::vector<cv::Mat> rvecs, tvecs;
    cv::Mat errors;
    int n = lens.SolveSquare(object_points_, image_points, rvecs, tvecs, errors);
    if (n <= 0) continue;
    MarkerPose m;
    m.id = ids[i];
    SetSolutions(rvecs, tvecs, errors, n, m);
    for (int k = 0; k < 4; ++k)
      m.side_px += cv::norm(image_points[k] - image_points[(k + 1) % 4]);
    m.side_px /= 4;
    m.tracked = IsTracked(m.id);
    for (int k = 0; k < 4; ++k) m.corners[k] = corners[i][k];
    // With minMarkerDistanceRate lowered, one printed marker may come out twice: its
    // outer border quad and, on sharp frames, an inner quad about one cell smaller that
    // decodes to the same id and reprojects as well (and reads depth ~10% too far).
    // Keep the outer one: the larger of such twins.
    cv::Point2d centre =
        (image_points[0] + image_points[1] + image_points[2] + image_points[3]) / 4;
    auto twin =
        std::find_if(out.markers.begin(), out.markers.end(), [&](const MarkerPose& o) {
          size_t k = &o - out.markers.data();
          return o.id == m.id && cv::norm(centres[k] - centre) < m.side_px / 4;
        });
    if (twin != out.markers.end()) {
      if (m.side_px > twin->side_px) *twin = m;
      continue;
    }
    centres.push_back(centre);
    out.markers.push_back(m);
  }
  std::sort(out.markers.begin(), out.markers.end(),
            [](const MarkerPose& a, const MarkerPose& b) { return a.id < b.id; });
  return out;
}

}  // namespace luxpose::vision
