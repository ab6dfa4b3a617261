#include "vision/intrinsics_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "common/text.h"
#include "vision/dictionary.h"

namespace luxpose::vision {
namespace {

// Board corners found in each view: image points, and for ChArUco their ids.
struct Found {
  std::vector<cv::Mat> corners;  // Nx1 CV_32FC2, one per used view
  std::vector<cv::Mat> ids;      // Nx1 CV_32S (ChArUco only)
  std::vector<size_t> view_of;   // index into the views of each used one
};

cv::Ptr<cv::aruco::CharucoBoard> MakeCharuco(const BoardSpec& b) {
  auto dict = cv::aruco::getPredefinedDictionary(*DictionaryId(b.dictionary));
  return cv::aruco::CharucoBoard::create(b.squares_x, b.squares_y,
                                         static_cast<float>(b.square_mm),
                                         static_cast<float>(b.marker_mm), dict);
}

int FindCharucoCorners(const cv::Ptr<cv::aruco::CharucoBoard>& board, const cv::Mat& gray,
                       cv::Mat& corners, cv::Mat& ids) {
  std::vector<std::vector<cv::Point2f>> markers;
  std::vector<int> marker_ids;
  auto params = cv::aruco::DetectorParameters::create();
  cv::aruco::detectMarkers(gray, board->dictionary, markers, marker_ids, params);
  if (marker_ids.empty()) return 0;
  return cv::aruco::interpolateCornersCharuco(markers, marker_ids, gray, board, corners,
                                              ids);
}

cv::Size InnerCorners(const BoardSpec& b) { return {b.squares_x - 1, b.squares_y - 1}; }

int FindChessboardCorners(const BoardSpec& b, const cv::Mat& gray, cv::Mat& corners) {
  bool found = cv::findChessboardCorners(gray, InnerCorners(b), corners,
                                         cv::CALIB_CB_ADAPTIVE_THRESH |
                                             cv::CALIB_CB_NORMALIZE_IMAGE |
                                             cv::CALIB_CB_FAST_CHECK);
  if (!found) return 0;
  // A window of a third of the smallest square seen, so that it never reaches the next
  // corner.
  double square = 1e9;
  cv::Size inner = InnerCorners(b);
  for (int i = 0; i + 1 < corners.rows; ++i) {
    if ((i + 1) % inner.width == 0) continue;
    square = std::min(
        square, cv::norm(corners.at<cv::Point2f>(i) - corners.at<cv::Point2f>(i + 1)));
  }
  int half = std::clamp(static_cast<int>(square / 3), 2, 11);
  cv::cornerSubPix(
      gray, corners, cv::Size(half, half), cv::Size(-1, -1),
      cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 40, 0.001));
  return corners.rows * corners.cols;
}

std::vector<cv::Point3f> ChessboardPoints(const BoardSpec& b) {
  std::vector<cv::Point3f> points;
  cv::Size inner = InnerCorners(b);
  for (int r = 0; r < inner.height; ++r) {
    for (int c = 0; c < inner.width; ++c) {
      points.emplace_back(static_cast<float>((c + 1) * b.square_mm),
                          static_cast<float>((r + 1) * b.square_mm), 0.f);
    }
  }
  return points;
}

// The board points each used view's corners are of.
std::vector<std::vector<cv::Point3f>> ObjectPoints(
    const BoardSpec& b, const cv::Ptr<cv::aruco::CharucoBoard>& charuco,
    const Found& found) {
  std::vector<std::vector<cv::Point3f>> object;
  for (size_t j = 0; j < found.corners.size(); ++j) {
    if (!charuco) {
      object.push_back(ChessboardPoints(b));
      continue;
    }
    std::vector<cv::Point3f> points;
    for (int r = 0; r < found.ids[j].rows; ++r)
      points.push_back(charuco->chessboardCorners[found.ids[j].at<int>(r)]);
    object.push_back(std::move(points));
  }
  return object;
}

// cv::fisheye's fit of the camera matrix and k1..k4 (no skew); the RMS over every
// corner and each used view's own, from the points projected back.
double FitFisheye(const std::vector<std::vector<cv::Point3f>>& object, const Found& found,
                  cv::Size size, cv::Mat& k, cv::Mat& d, cv::Mat& per_view) {
  std::vector<cv::Mat> rvecs, tvecs;
  cv::fisheye::calibrate(
      object, found.corners, size, k, d, rvecs, tvecs,
      cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-10));
  per_view.create(static_cast<int>(object.size()), 1, CV_64F);
  double squared = 0;
  size_t points = 0;
  for (size_t j = 0; j < object.size(); ++j) {
    std::vector<cv::Point2f> back;
    cv::fisheye::projectPoints(object[j], back, rvecs[j], tvecs[j], k, d);
    double view_squared = 0;
    for (size_t i = 0; i < back.size(); ++i) {
      const cv::Point2f diff =
          back[i] - found.corners[j].at<cv::Point2f>(static_cast<int>(i));
      view_squared += diff.dot(diff);
    }
    per_view.at<double>(static_cast<int>(j)) = std::sqrt(view_squared / back.size());
    squared += view_squared;
    points += back.size();
  }
  return std::sqrt(squared / points);
}

Status CheckSizes(const std::vector<CalibrationView>& views) {
  if (views.empty()) return InvalidArgument("no views to calibrate from");
  for (const CalibrationView& v : views) {
    if (v.gray.type() != CV_8UC1 || v.gray.size() != views[0].gray.size()) {
      return InvalidArgument("view " + v.name + " is not an 8-bit gray image of " +
                             std::to_string(views[0].gray.cols) + "x" +
                             std::to_string(views[0].gray.rows) +
                             " pixels like the first; accepted: views of one camera at "
                             "one resolution");
    }
  }
  return Status::Ok();
}

Status TooFew(const std::vector<ViewFit>& fits, int used) {
  std::ostringstream msg;
  msg << used << " of " << fits.size() << " views show at least " << kMinBoardCorners
      << " board corners; accepted: at least " << kMinCalibrationViews
      << " such views (corners found:";
  for (size_t i = 0; i < fits.size() && i < 20; ++i)
    msg << (i ? ", " : " ") << fits[i].name << " " << fits[i].corners;
  if (fits.size() > 20) msg << ", ...";
  msg << ")";
  return InvalidArgument(msg.str());
}

Intrinsics FromMatrices(const cv::Mat& k, const cv::Mat& d, cv::Size size) {
  Intrinsics in{
      k.at<double>(0, 0), k.at<double>(1, 1), k.at<double>(0, 2), k.at<double>(1, 2), {},
      size.width,         size.height};
  // (An empty Mat's iterators divide by zero.)
  if (!d.empty()) in.distortion.assign(d.ptr<double>(), d.ptr<double>() + d.total());
  return in;
}

// OpenCV's 18 standard deviations (fx fy cx cy, then k1 k2 p1 p2 k3 k4 k5 k6 s1..s4 tx
// ty) as the fit's `terms` distortion terms.
IntrinsicsStdDev StdDevOf(const cv::Mat& sd, size_t terms) {
  auto at = [&](size_t i) { return i < sd.total() ? sd.at<double>(int(i)) : 0.0; };
  IntrinsicsStdDev out{at(0), at(1), at(2), at(3), {}};
  for (size_t i = 0; i < terms; ++i) out.distortion.push_back(at(4 + i));
  return out;
}

// INVALID_ARGUMENT unless the fit is a calibration (see kMaxFitRmsPx, kFocalRange).
Status CheckPlausible(const IntrinsicsFit& fit) {
  const Intrinsics& in = fit.intrinsics;
  const double side = std::max(in.width, in.height);
  auto focal_ok = [&](double f) {
    return f >= kFocalRange[0] * side && f <= kFocalRange[1] * side;
  };
  const bool square = in.fx <= 2 * in.fy && in.fy <= 2 * in.fx;
  if (fit.rms_px <= kMaxFitRmsPx && focal_ok(in.fx) && focal_ok(in.fy) && square) {
    return Status::Ok();
  }
  char text[400];
  std::snprintf(text, sizeof text,
                "the views do not calibrate: RMS reprojection error %.2f px (a "
                "calibration has at most %.1f), fx %.2f, fy %.2f px for %dx%d images "
                "(plausible: %.0f to %.0f px); most likely the board given (--board, "
                "--squares, --square-mm, --marker-mm, --dictionary) is not the one in "
                "the views",
                fit.rms_px, kMaxFitRmsPx, in.fx, in.fy, in.width, in.height,
                kFocalRange[0] * side, kFocalRange[1] * side);
  return InvalidArgument(text);
}

}  // namespace

std::vector<IllDeterminedTerm> IllDeterminedTerms(const Intrinsics& fitted,
                                                  const IntrinsicsStdDev& std_dev) {
  static const char* kNames[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  auto sd = [&](size_t i) {
    return i < std_dev.distortion.size() ? std_dev.distortion[i] : 0.0;
  };
  const bool rational = sd(5) > 0 || sd(6) > 0 || sd(7) > 0;
  const bool k3_free = sd(4) > 0 && !rational;
  std::vector<IllDeterminedTerm> terms;
  for (size_t i = 0; i < std::size(kNames); ++i) {
    const double value = fitted.Coefficient(i);
    if (sd(i) <= 0) continue;  // held fixed
    IllDeterminedTerm t{kNames[i], value, sd(i)};
    t.comparable = std::abs(value) >= kNegligibleTerm &&
                   sd(i) >= kIllDeterminedShare * std::abs(value);
    t.large = sd(i) >= kIllDeterminedStdDev;
    t.runaway_k3 = i == 4 && !rational && std::abs(value) > kRunawayK3;
    t.k3_free = k3_free;
    if (t.comparable || t.large || t.runaway_k3) terms.push_back(t);
  }
  return terms;
}

std::string DistortionWarning(const IllDeterminedTerm& t) {
  std::vector<std::string> why;
  if (t.comparable) {
    why.push_back("its standard deviation is " +
                  ShowNumber(std::round(100 * t.std_dev / std::abs(t.value))) +
                  "% of it");
  } else if (t.large) {
    why.push_back("its standard deviation is " + ShowNumber(kIllDeterminedStdDev) +
                  " or more");
  }
  if (t.runaway_k3) {
    why.push_back("|k3| is above " + ShowNumber(kRunawayK3) +
                  " (a lens's k3 is a few tenths at most)");
  }
  std::string text = t.name + " " + ShowNumber(t.value, 6) + " (standard deviation " +
                     ShowNumber(t.std_dev, 6) + ") is not determined by the views: ";
  for (size_t i = 0; i < why.size(); ++i) text += (i ? ", and " : "") + why[i];
  return text + (t.k3_free
                     ? "; hold k3 at 0 (--fix-k3) or add views with the board "
                       "at the image's edges and corners"
                     : "; add views with the board at the image's edges and corners");
}

Result<IntrinsicsFit> CalibrateIntrinsics(const BoardSpec& board,
                                          const std::vector<CalibrationView>& views,
                                          const LensModelChoice& lens) {
  if (lens.fix_k3 + lens.rational + lens.fisheye > 1) {
    return InvalidArgument(
        "one lens model at a time: fix k3, fit the rational model or the fisheye one");
  }
  LUXPOSE_RETURN_IF_ERROR(CheckBoard(board));
  LUXPOSE_RETURN_IF_ERROR(CheckSizes(views));
  bool charuco = board.kind == "charuco";
  auto charuco_board = charuco ? MakeCharuco(board) : nullptr;
  IntrinsicsFit fit;
  Found found;
  for (size_t i = 0; i < views.size(); ++i) {
    ViewFit view{views[i].name};
    cv::Mat corners, ids;
    view.corners = charuco
                       ? FindCharucoCorners(charuco_board, views[i].gray, corners, ids)
                       : FindChessboardCorners(board, views[i].gray, corners);
    view.used = view.corners >= kMinBoardCorners;
    if (view.used) {
      found.corners.push_back(corners);
      found.ids.push_back(ids);
      found.view_of.push_back(i);
    }
    fit.views.push_back(view);
  }
  fit.views_used = static_cast<int>(found.view_of.size());
  if (fit.views_used < kMinCalibrationViews) return TooFew(fit.views, fit.views_used);

  cv::Size size = views[0].gray.size();
  const int flags = (lens.fix_k3 ? cv::CALIB_FIX_K3 : 0) |
                    (lens.rational ? cv::CALIB_RATIONAL_MODEL : 0);
  cv::Mat k, d, per_view, std_dev;
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    if (lens.fisheye) {
      fit.rms_px = FitFisheye(ObjectPoints(board, charuco_board, found), found, size, k,
                              d, per_view);
    } else {
      // The overload with standard deviations (Python's calibrateCameraExtended), for
      // ChArUco too: calibrateCameraCharuco calls it with the same board points.
      fit.rms_px = cv::calibrateCamera(ObjectPoints(board, charuco_board, found),
                                       found.corners, size, k, d, rvecs, tvecs, std_dev,
                                       cv::noArray(), per_view, flags);
    }
  } catch (const cv::Exception& e) {
    return InvalidArgument("the views do not calibrate: " + e.err.substr(0, 200));
  }
  k.convertTo(k, CV_64F);
  d.convertTo(d, CV_64F);
  per_view.convertTo(per_view, CV_64F);
  for (size_t j = 0; j < found.view_of.size(); ++j)
    fit.views[found.view_of[j]].error_px = per_view.at<double>(static_cast<int>(j));
  fit.intrinsics = FromMatrices(k, d.reshape(1, 1), size);
  if (lens.fisheye) fit.intrinsics.model = DistortionModel::kFisheye;
  LUXPOSE_RETURN_IF_ERROR(CheckPlausible(fit));
  if (lens.fisheye) return fit;
  fit.std_dev = StdDevOf(std_dev, fit.intrinsics.distortion.size());
  for (const IllDeterminedTerm& term : IllDeterminedTerms(fit.intrinsics, *fit.std_dev))
    fit.warnings.push_back(DistortionWarning(term));
  return fit;
}

}  // namespace luxpose::vision
