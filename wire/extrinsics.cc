#include "wire/extrinsics.h"

#include "wire/enums.h"

namespace luxpose::wire {
namespace {

void ToProto(const Eigen::Vector3d& v, v1::Point3* p) {
  p->set_x_mm(v.x());
  p->set_y_mm(v.y());
  p->set_z_mm(v.z());
}

}  // namespace

void ToProto(const Extrinsics& e, v1::Extrinsics* p) {
  const RigidTransform& t = e.transform;
  for (int k = 0; k < 9; ++k) p->add_rotation(t.rotation(k / 3, k % 3));
  ToProto(t.translation_mm, p->mutable_translation());
  p->set_scale(t.scale);
  const AxisAngle aa = AxisAngleOf(t.rotation);
  ToProto(aa.axis, p->mutable_axis());
  p->set_angle_deg(aa.degrees);
  p->set_source(e.source);
  p->set_source_kind(ExtrinsicsSourceOf(e.source));
  p->set_pairs(e.pairs);
  p->set_rms_mm(e.rms_mm);
  p->set_max_residual_mm(e.max_residual_mm);
  p->set_id(e.id);
  p->set_set_by(e.set_by);
  p->set_set_at_unix(e.set_at_unix);
}

void ToProto(const ExtrinsicsChange& c, v1::ExtrinsicsChange* p) {
  p->set_id(c.id);
  p->set_cleared(c.cleared);
  p->set_rolled_back(c.rolled_back);
  if (!c.cleared) ToProto(c.extrinsics, p->mutable_extrinsics());
  p->set_set_by(c.extrinsics.set_by);
  p->set_set_at_unix(c.extrinsics.set_at_unix);
}

Result<RigidTransform> FromProto(const v1::Extrinsics& p) {
  if (p.rotation_size() != 9)
    return InvalidArgument("the rotation must have 9 numbers (3x3, row-major); got " +
                           std::to_string(p.rotation_size()));
  RigidTransform t;
  for (int k = 0; k < 9; ++k) t.rotation(k / 3, k % 3) = p.rotation(k);
  t.translation_mm = {p.translation().x_mm(), p.translation().y_mm(),
                      p.translation().z_mm()};
  t.scale = p.scale() == 0 ? 1 : p.scale();
  return t;
}

std::vector<PointPair> FromProto(const v1::PointPairs& p) {
  std::vector<PointPair> out;
  out.reserve(static_cast<size_t>(p.pairs_size()));
  for (const v1::PointPair& q : p.pairs()) {
    out.push_back({{q.camera_x_mm(), q.camera_y_mm(), q.camera_z_mm()},
                   {q.robot_x_mm(), q.robot_y_mm(), q.robot_z_mm()}});
  }
  return out;
}

namespace {

// How x and y move with z at this answer: along the measured ray (x/z, y/z) where they
// were passed through, not at all where the version corrected them.
Eigen::Vector3d DepthDirection(const v1::Prediction& p) {
  const v1::Measurement& m = p.measured();
  const bool on_ray = m.z_mm() > 0;
  return {on_ray && !p.x_corrected() ? m.x_mm() / m.z_mm() : 0,
          on_ray && !p.y_corrected() ? m.y_mm() / m.z_mm() : 0, 1};
}

}  // namespace

void AddRobotFrame(const Extrinsics& e, v1::Prediction* p) {
  const RigidTransform& t = e.transform;
  const Eigen::Vector3d at(p->x_mm(), p->y_mm(), p->z_mm());
  const Eigen::Vector3d robot = t.Apply(at);
  p->set_robot_x_mm(robot.x());
  p->set_robot_y_mm(robot.y());
  p->set_robot_z_mm(robot.z());
  // z's error moves a passed-through x and y with it: Σ = σz² d dᵀ + diag(σx², σy², 0).
  const Eigen::Vector3d d = DepthDirection(*p);
  Eigen::Matrix3d sigma = p->z_sd_mm() * p->z_sd_mm() * d * d.transpose();
  sigma(0, 0) += p->x_sd_mm() * p->x_sd_mm();
  sigma(1, 1) += p->y_sd_mm() * p->y_sd_mm();
  const Eigen::Matrix3d cov = t.MapCovariance(sigma);
  p->clear_robot_covariance_mm2();
  for (int k = 0; k < 9; ++k) p->add_robot_covariance_mm2(cov(k / 3, k % 3));
  if (p->confidence() > 0) {
    ToProto(t.Apply(at + d * (p->z_lo_mm() - p->z_mm())), p->mutable_robot_z_lo());
    ToProto(t.Apply(at + d * (p->z_hi_mm() - p->z_mm())), p->mutable_robot_z_hi());
  } else {
    p->clear_robot_z_lo();
    p->clear_robot_z_hi();
  }
  p->set_extrinsics_id(e.id);
}

}  // namespace luxpose::wire
