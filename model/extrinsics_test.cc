// FitExtrinsics and ValidateTransform (model/extrinsics.h): transforms recovered from
// point pairs, degenerate pairs and improper rotations refused.
#include "model/extrinsics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "common/status.h"

namespace luxpose {
namespace {

// A known transform (a rotation about a skewed axis, a translation) recovered from noisy
// pairs: within 0.1 mm and 0.01 degrees.
RigidTransform SkewedTransform() {
  RigidTransform t;
  t.rotation =
      Eigen::AngleAxisd(37.0 * M_PI / 180, Eigen::Vector3d(1, -2, 3).normalized())
          .toRotationMatrix();
  t.translation_mm = {412.5, -233.1, 87.9};
  return t;
}

std::vector<PointPair> NoisyPairs(const RigidTransform& t, int n, double noise_mm) {
  std::vector<PointPair> pairs;
  uint64_t state = 12345;
  auto uniform = [&] {  // deterministic, in [-1, 1)
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 4503599627370496.0 - 1;
  };
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d camera(150 * uniform(), 100 * uniform(), 450 + 150 * uniform());
    const Eigen::Vector3d noise(uniform(), uniform(), uniform());
    pairs.push_back({camera, t.Apply(camera) + noise_mm * noise});
  }
  return pairs;
}

TEST(Extrinsics, RecoversASkewedTransformFromNoisyPairs) {
  const RigidTransform truth = SkewedTransform();
  auto fit = FitExtrinsics(NoisyPairs(truth, 40, 0.05), false);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const double angle_error =
      Eigen::AngleAxisd(fit->transform.rotation * truth.rotation.transpose()).angle() *
      180 / M_PI;
  const double translation_error =
      (fit->transform.translation_mm - truth.translation_mm).norm();
  std::printf(
      "recovered: rotation within %.5f deg, translation within %.4f mm, RMS %.4f mm\n",
      angle_error, translation_error, fit->rms_mm);
  EXPECT_LT(angle_error, 0.01);
  EXPECT_LT(translation_error, 0.1);
  EXPECT_DOUBLE_EQ(fit->transform.scale, 1);
  EXPECT_LT(fit->rms_mm, 0.1);
  EXPECT_EQ(fit->residuals_mm.size(), 40u);
  EXPECT_TRUE(ValidateTransform(fit->transform).ok());
  const AxisAngle aa = AxisAngleOf(fit->transform.rotation);
  EXPECT_NEAR(aa.degrees, 37, 0.01);
  EXPECT_NEAR(aa.axis.dot(Eigen::Vector3d(1, -2, 3).normalized()), 1, 1e-6);
  // Any point maps within 0.1 mm of where the true transform puts it.
  const Eigen::Vector3d p(40, -25, 520);
  EXPECT_LT((fit->transform.Apply(p) - truth.Apply(p)).norm(), 0.1);
}

TEST(Extrinsics, FitsAScaleOnlyWhenAsked) {
  RigidTransform truth = SkewedTransform();
  truth.scale = 1.02;
  auto rigid = FitExtrinsics(NoisyPairs(truth, 20, 0), false);
  auto scaled = FitExtrinsics(NoisyPairs(truth, 20, 0), true);
  ASSERT_TRUE(rigid.ok() && scaled.ok());
  EXPECT_NEAR(scaled->transform.scale, 1.02, 1e-9);
  EXPECT_LT(scaled->rms_mm, 1e-6);
  EXPECT_GT(rigid->rms_mm, 1);  // 2% of ~500 mm that a rigid fit cannot take up
}

TEST(Extrinsics, DegenerateAndBadPairsAreRefusedSayingWhy) {
  const RigidTransform t = SkewedTransform();
  auto refused = [](const std::vector<PointPair>& pairs) {
    auto fit = FitExtrinsics(pairs, false);
    EXPECT_EQ(fit.status().code(), Code::kInvalidArgument);
    return fit.status().message();
  };
  auto pairs = NoisyPairs(t, 2, 0);
  EXPECT_NE(refused(pairs).find("at least 3 point pairs; got 2"), std::string::npos);
  std::vector<PointPair> line;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d c(10.0 * i, 20.0 * i, 400 + 5.0 * i);
    line.push_back({c, t.Apply(c)});
  }
  EXPECT_NE(refused(line).find("camera points are collinear"), std::string::npos);
  std::vector<PointPair> same(4, {Eigen::Vector3d(1, 2, 300), t.Apply({1, 2, 300})});
  EXPECT_NE(refused(same).find("camera points are coincident"), std::string::npos);
  pairs = NoisyPairs(t, 6, 0);
  for (auto& p : pairs) p.robot_mm = {5, 5, 5};
  EXPECT_NE(refused(pairs).find("robot points are coincident"), std::string::npos);
  pairs = NoisyPairs(t, 6, 0);
  pairs[3].robot_mm.y() = std::nan("");
  EXPECT_NE(refused(pairs).find("point pair 4"), std::string::npos);
}

TEST(Extrinsics, OnlyProperRotationsAreAccepted) {
  RigidTransform t = SkewedTransform();
  EXPECT_TRUE(ValidateTransform(t).ok());
  t.rotation(0, 0) += 2e-6;
  EXPECT_NE(ValidateTransform(t).message().find("not orthonormal"), std::string::npos);
  t = SkewedTransform();
  t.rotation.col(0) *= -1;  // a reflection
  EXPECT_NE(ValidateTransform(t).message().find("reflection"), std::string::npos);
  t = SkewedTransform();
  t.translation_mm.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ValidateTransform(t).code(), Code::kInvalidArgument);
  // Σ maps as R Σ Rᵀ: a depth-only variance stays one of the same size along R's z.
  t = SkewedTransform();
  const Eigen::Matrix3d cov = t.MapCovariance(Eigen::Vector3d(0, 0, 4).asDiagonal());
  const Eigen::Vector3d along = t.rotation.col(2);
  EXPECT_NEAR(along.dot(cov * along), 4, 1e-12);
  EXPECT_NEAR(cov.trace(), 4, 1e-12);
}

}  // namespace
}  // namespace luxpose
