#include "model/extrinsics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/text.h"
#include "model/sample.h"

namespace luxpose {
namespace {

// Below this spread (mm, RMS about the centroid along a principal direction) a point
// set has no extent that way.
constexpr double kDegenerateMm = 1e-3;

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Why one side's points cannot fix a rotation, or empty: coincident (no extent) or
// collinear (extent along one direction only).
std::string Degeneracy(const Eigen::Matrix3Xd& points) {
  const Eigen::Vector3d centroid = points.rowwise().mean();
  const Eigen::Matrix3Xd centered = points.colwise() - centroid;
  Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centered);
  const Eigen::Vector3d s = svd.singularValues() / std::sqrt(double(points.cols()));
  if (s(0) < kDegenerateMm) return "coincident (all within 1 µm of each other)";
  if (s(1) < kDegenerateMm || s(1) < 1e-9 * s(0))
    return "collinear (they lie on one line: no rotation about it can be told)";
  return "";
}

Status CheckPairs(const std::vector<PointPair>& pairs) {
  if (pairs.size() < kMinPointPairs)
    return InvalidArgument("extrinsics need at least 3 point pairs; got " +
                           std::to_string(pairs.size()));
  if (pairs.size() > kMaxPointPairs)
    return InvalidArgument("at most " + std::to_string(kMaxPointPairs) +
                           " point pairs are accepted; got " +
                           std::to_string(pairs.size()));
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (!Finite(pairs[i].camera_mm) || !Finite(pairs[i].robot_mm) ||
        pairs[i].camera_mm.cwiseAbs().maxCoeff() > kMaxPositionMm ||
        pairs[i].robot_mm.cwiseAbs().maxCoeff() > kMaxPositionMm)
      return InvalidArgument("point pair " + std::to_string(i + 1) +
                             ": coordinates must be finite and within +-100 m");
  }
  return Status::Ok();
}

}  // namespace

AxisAngle AxisAngleOf(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  AxisAngle out;
  out.degrees = aa.angle() * 180 / std::numbers::pi;
  if (out.degrees > 1e-12) out.axis = aa.axis().normalized();
  return out;
}

Result<ExtrinsicsFit> FitExtrinsics(const std::vector<PointPair>& pairs,
                                    bool with_scale) {
  LUXPOSE_RETURN_IF_ERROR(CheckPairs(pairs));
  Eigen::Matrix3Xd camera(3, pairs.size()), robot(3, pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    camera.col(static_cast<Eigen::Index>(i)) = pairs[i].camera_mm;
    robot.col(static_cast<Eigen::Index>(i)) = pairs[i].robot_mm;
  }
  const std::pair<const char*, const Eigen::Matrix3Xd*> sides[] = {{"camera", &camera},
                                                                   {"robot", &robot}};
  for (const auto& [side, points] : sides) {
    if (std::string why = Degeneracy(*points); !why.empty())
      return InvalidArgument(std::string("the ") + side + " points are " + why +
                             "; accepted: at least 3 pairs not on one line");
  }
  const Eigen::Matrix4d m = Eigen::umeyama(camera, robot, with_scale);
  ExtrinsicsFit fit;
  fit.transform.scale = with_scale ? m.block<3, 3>(0, 0).col(0).norm() : 1;
  fit.transform.rotation = m.block<3, 3>(0, 0) / fit.transform.scale;
  fit.transform.translation_mm = m.block<3, 1>(0, 3);
  double sum_sq = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const double r = (fit.transform.Apply(pairs[i].camera_mm) - pairs[i].robot_mm).norm();
    fit.residuals_mm.push_back(r);
    sum_sq += r * r;
    fit.max_residual_mm = std::max(fit.max_residual_mm, r);
  }
  fit.rms_mm = std::sqrt(sum_sq / static_cast<double>(pairs.size()));
  return fit;
}

Status ValidateTransform(const RigidTransform& t) {
  if (!t.rotation.allFinite() || !t.translation_mm.allFinite() || !std::isfinite(t.scale))
    return InvalidArgument("the transform's numbers must be finite");
  const double off = (t.rotation * t.rotation.transpose() - Eigen::Matrix3d::Identity())
                         .cwiseAbs()
                         .maxCoeff();
  if (off > 1e-6)
    return InvalidArgument(
        "the rotation is not orthonormal (R Rᵀ differs from I by up to " +
        ShowNumber(off, 3) + "); accepted: within 1e-6");
  if (t.rotation.determinant() < 0)
    return InvalidArgument(
        "the rotation is a reflection (determinant -1); accepted: a proper rotation");
  if (t.translation_mm.cwiseAbs().maxCoeff() > kMaxPositionMm)
    return InvalidArgument("the translation must be within +-100 m");
  if (!(t.scale > 0.5 && t.scale < 2))
    return InvalidArgument("the scale must lie in (0.5, 2); got " +
                           ShowNumber(t.scale, 6));
  return Status::Ok();
}

}  // namespace luxpose
