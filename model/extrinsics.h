// Extrinsics: where a camera sits in its robot's frame, as the rigid transform
// robot_T_camera (p_robot = scale * R * p_camera + t, in mm), estimated from point pairs
// (a corrected camera position and where the robot touched or reached it) by least
// squares (Umeyama), or given as a matrix; and what it does to an answer: the corrected
// position and its covariance mapped into the robot's frame.
//
// Pure math; no I/O. Safe from any thread.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace luxpose {

struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  double scale = 1;  // 1 unless fitted --with-scale

  Eigen::Vector3d Apply(const Eigen::Vector3d& camera_mm) const {
    return scale * (rotation * camera_mm) + translation_mm;
  }
  // A covariance of the camera frame (mm²) in the robot's: s² R Σ Rᵀ.
  Eigen::Matrix3d MapCovariance(const Eigen::Matrix3d& camera) const {
    return scale * scale * rotation * camera * rotation.transpose();
  }
};

// The rotation as an axis (unit) and an angle in degrees, [0, 180].
struct AxisAngle {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double degrees = 0;
};
AxisAngle AxisAngleOf(const Eigen::Matrix3d& rotation);

// A camera's extrinsics as stored: the transform and where it came from.
struct Extrinsics {
  int64_t id = 0;  // its row in the camera's history, set by the store
  RigidTransform transform;
  std::string source;  // "pairs" or "matrix"
  // From pairs: how many, and the fit's RMS and largest residual (mm); 0 from a matrix.
  int64_t pairs = 0;
  double rms_mm = 0, max_residual_mm = 0;
  std::vector<double> residuals_mm;  // per pair, in the order given
  std::string set_by;
  int64_t set_at_unix = 0;
};

// A corrected camera position and where the robot found the same point.
struct PointPair {
  Eigen::Vector3d camera_mm;
  Eigen::Vector3d robot_mm;
};

struct ExtrinsicsFit {
  RigidTransform transform;
  std::vector<double> residuals_mm;  // |robot - T(camera)| per pair
  double rms_mm = 0, max_residual_mm = 0;
};

// Pairs to fit at least, and most accepted in one fit.
inline constexpr size_t kMinPointPairs = 3;
inline constexpr size_t kMaxPointPairs = 100'000;

// The least-squares rigid transform (with a scale when `with_scale`) taking the camera
// points onto the robot points. INVALID_ARGUMENT when pairs are fewer than 3 or more
// than kMaxPointPairs, a coordinate is not finite (which pair), or either side's points
// are coincident or collinear (which side): such a set leaves a rotation free.
Result<ExtrinsicsFit> FitExtrinsics(const std::vector<PointPair>& pairs, bool with_scale);

// INVALID_ARGUMENT unless the rotation is orthonormal within 1e-6 with determinant +1,
// every number is finite, positions within kMaxPositionMm and the scale in (0.5, 2).
Status ValidateTransform(const RigidTransform& t);

// Extrinsics shared read-only by the answers made with them (null: none).
using ExtrinsicsHandle = std::shared_ptr<const Extrinsics>;

}  // namespace luxpose
