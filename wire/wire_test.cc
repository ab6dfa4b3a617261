// Wire conversions of samples, cameras, runs, events, extrinsics and frames (wire/*.h):
// each pair that exists both ways round-trips field by field, and each one-way
// conversion sets the message's fields.
#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "wire/camera.h"
#include "wire/events.h"
#include "wire/extrinsics.h"
#include "wire/sample.h"
#include "wire/vision.h"

namespace luxpose::wire {
namespace {

void ExpectSameMeasurement(const Measurement& a, const Measurement& b) {
  EXPECT_EQ(a.x_mm, b.x_mm);
  EXPECT_EQ(a.y_mm, b.y_mm);
  EXPECT_EQ(a.z_mm, b.z_mm);
  EXPECT_EQ(a.lux, b.lux);
}

TEST(WireSample, MeasurementRoundTrips) {
  const Measurement m{1.25, -2.5, 480.125, 210.5};
  v1::Measurement p;
  ToProto(m, &p);
  EXPECT_EQ(p.x_mm(), 1.25);
  EXPECT_EQ(p.y_mm(), -2.5);
  EXPECT_EQ(p.z_mm(), 480.125);
  EXPECT_EQ(p.lux(), 210.5);
  ExpectSameMeasurement(FromProto(p), m);
}

Sample SampleAt(std::optional<int32_t> stop) {
  Sample s;
  s.measured = {-13.25, 23.5, 322.75, 250};
  s.true_x_mm = 0.5, s.true_y_mm = -1.5, s.true_z_mm = 250.125;
  s.stop = stop;
  return s;
}

// The stop is optional: stop 0 is kept as set, a missing stop stays missing.
TEST(WireSample, SampleRoundTripsWithAndWithoutStop) {
  for (std::optional<int32_t> stop :
       {std::optional<int32_t>(7), std::optional<int32_t>(0), std::optional<int32_t>()}) {
    const Sample s = SampleAt(stop);
    v1::Sample p;
    ToProto(s, &p);
    EXPECT_EQ(p.measured_x_mm(), -13.25);
    EXPECT_EQ(p.lux(), 250);
    EXPECT_EQ(p.true_z_mm(), 250.125);
    EXPECT_EQ(p.has_stop(), stop.has_value());
    const Sample back = FromProto(p);
    ExpectSameMeasurement(back.measured, s.measured);
    EXPECT_EQ(back.true_x_mm, 0.5);
    EXPECT_EQ(back.true_y_mm, -1.5);
    EXPECT_EQ(back.true_z_mm, 250.125);
    EXPECT_EQ(back.stop, stop);
    EXPECT_FALSE(back.detection);
  }
}

TEST(WireSample, ProblemSetsRowFieldReasonAndSource) {
  v1::SampleError p;
  ToProto(SampleProblem{12, {"true_z_mm", "-3 must be above 0"}, "stop0011_f000.png"},
          &p);
  EXPECT_EQ(p.row(), 12);
  EXPECT_EQ(p.field(), "true_z_mm");
  EXPECT_EQ(p.reason(), "-3 must be above 0");
  EXPECT_EQ(p.source(), "stop0011_f000.png");
}

TEST(WireSample, DetectedStopSetsEveryField) {
  DetectedStop stop;
  stop.row = 4;
  stop.source = "stop0003_f000.png and 29 more";
  stop.sample = SampleAt(3);
  stop.sample.detection = DetectionStats{30, 25, 24, 0.1, 0.2, 0.35, 0.45, 0.55, 2};
  v1::StopDetection p;
  ToProto(stop, &p);
  EXPECT_EQ(p.row(), 4);
  EXPECT_EQ(p.frames(), 30);
  EXPECT_EQ(p.frames_used(), 25);
  EXPECT_EQ(p.frames_found(), 24);
  EXPECT_EQ(p.measured_x_mm(), -13.25);
  EXPECT_EQ(p.measured_y_mm(), 23.5);
  EXPECT_EQ(p.measured_z_mm(), 322.75);
  EXPECT_EQ(p.z_spread_mm(), 0.35);
  EXPECT_EQ(p.reprojection_px(), 0.45);
  EXPECT_EQ(p.ambiguity(), 0.55);
  EXPECT_EQ(p.frames_outliers(), 2);
  EXPECT_EQ(p.source(), "stop0003_f000.png and 29 more");
}

void ExpectSameIntrinsics(const Intrinsics& a, const Intrinsics& b) {
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
  EXPECT_EQ(a.distortion, b.distortion);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.model, b.model);
}

Intrinsics Lens(DistortionModel model, std::vector<double> distortion) {
  Intrinsics in{812.5, 810.25, 320.5, 240.75, std::move(distortion), 640, 480};
  in.model = model;
  return in;
}

// Every distortion model, with 0, 4, 5 and 14 terms; the legacy k1..k3 fields are set
// for radial-tangential lenses only.
TEST(WireCamera, IntrinsicsRoundTripForEveryModel) {
  std::vector<double> rational;
  for (int i = 0; i < 14; ++i) rational.push_back(0.001 * (i + 1));
  const std::pair<Intrinsics, v1::DistortionModel> lenses[] = {
      {Lens(DistortionModel::kRadialTangential, {-0.1, 0.01, 0.001, 0.002, 0.003}),
       v1::DISTORTION_MODEL_RADIAL_TANGENTIAL},
      {Lens(DistortionModel::kRadialTangential, rational),
       v1::DISTORTION_MODEL_RADIAL_TANGENTIAL},
      {Lens(DistortionModel::kRadialTangential, {}),
       v1::DISTORTION_MODEL_RADIAL_TANGENTIAL},
      {Lens(DistortionModel::kFisheye, {0.05, -0.01, 0.002, -0.0005}),
       v1::DISTORTION_MODEL_FISHEYE}};
  for (const auto& [in, model] : lenses) {
    v1::Intrinsics p;
    ToProto(in, &p);
    EXPECT_EQ(p.distortion_model(), model);
    EXPECT_EQ(p.fx(), 812.5);
    EXPECT_EQ(p.height(), 480);
    EXPECT_EQ(p.distortion_size(), static_cast<int>(in.distortion.size()));
    const bool legacy = in.model == DistortionModel::kRadialTangential;
    EXPECT_EQ(LegacyTerms(p)[0], legacy ? in.Coefficient(0) : 0);
    EXPECT_EQ(LegacyTerms(p)[4], legacy ? in.Coefficient(4) : 0);
    ExpectSameIntrinsics(FromProto(p), in);
  }
}

// An old client sends k1, k2, p1, p2, k3 only: a radial-tangential lens takes them, a
// fisheye one (which never had them) does not.
TEST(WireCamera, IntrinsicsFromAnOldClientTakeTheLegacyTerms) {
  v1::Intrinsics p;
  p.set_fx(700);
  // The deprecated fields, as an old client sets them.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  p.set_k1(-0.2), p.set_k2(0.05), p.set_p1(0.001), p.set_p2(-0.002), p.set_k3(0.01);
#pragma GCC diagnostic pop
  const Intrinsics in = FromProto(p);
  EXPECT_EQ(in.model, DistortionModel::kRadialTangential);
  EXPECT_EQ(in.distortion, (std::vector<double>{-0.2, 0.05, 0.001, -0.002, 0.01}));
  EXPECT_EQ(in.fx, 700);
  EXPECT_FALSE(in.HasImageSize());
  p.set_distortion_model(v1::DISTORTION_MODEL_FISHEYE);
  EXPECT_TRUE(FromProto(p).distortion.empty());
  p.add_distortion(0.5);  // the list wins over the legacy terms
  p.set_distortion_model(v1::DISTORTION_MODEL_RADIAL_TANGENTIAL);
  EXPECT_EQ(FromProto(p).distortion, std::vector<double>{0.5});
}

VisionConfig Vision() {
  return {Lens(DistortionModel::kFisheye, {0.05, -0.01, 0.002, -0.0005}),
          {"DICT_APRILTAG_36h11", {3, 7}, 55.5}};
}

void ExpectSameVision(const VisionConfig& a, const VisionConfig& b) {
  ExpectSameIntrinsics(a.intrinsics, b.intrinsics);
  EXPECT_EQ(a.marker.dictionary, b.marker.dictionary);
  EXPECT_EQ(a.marker.ids, b.marker.ids);
  EXPECT_EQ(a.marker.side_mm, b.marker.side_mm);
}

TEST(WireCamera, VisionConfigRoundTrips) {
  v1::Camera p;
  ToProto(Vision(), &p);
  EXPECT_EQ(p.marker().dictionary(), "DICT_APRILTAG_36h11");
  ASSERT_EQ(p.marker().marker_ids_size(), 2);
  EXPECT_EQ(p.marker().marker_ids(1), 7);
  EXPECT_EQ(p.marker().side_mm(), 55.5);
  const std::optional<VisionConfig> back = VisionFromProto(p);
  ASSERT_TRUE(back);
  ExpectSameVision(*back, Vision());
  // Any marker (no ids) stays any marker.
  VisionConfig any = Vision();
  any.marker.ids.clear();
  v1::Camera q;
  ToProto(any, &q);
  EXPECT_TRUE(VisionFromProto(q)->marker.ids.empty());
}

TEST(WireCamera, NoIntrinsicsNorMarkerIsNoVision) {
  EXPECT_FALSE(VisionFromProto(v1::Camera()));
  v1::Camera marker_only;
  marker_only.mutable_marker()->set_dictionary("DICT_4X4_50");
  const std::optional<VisionConfig> v = VisionFromProto(marker_only);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->marker.dictionary, "DICT_4X4_50");
  EXPECT_EQ(v->intrinsics.fx, 0);
}

Camera Registered(std::optional<VisionConfig> vision) {
  Camera c;
  c.id = "cam-1";
  c.cell_id = "cell-7";
  c.description = "left rail, ring light";
  c.boundaries_lux = {120, 240.5};
  c.min_samples_per_range = 12;
  c.created_at_unix = 1'700'000'000;
  c.vision = std::move(vision);
  return c;
}

// The message lists every alias; FromProto reads the camera as a client registers it.
TEST(WireCamera, CameraRoundTripsWithAliasesAndServingVersion) {
  for (const std::optional<VisionConfig>& vision :
       {std::optional<VisionConfig>(Vision()), std::optional<VisionConfig>()}) {
    const Camera c = Registered(vision);
    v1::Camera p;
    ToProto(c, 3, {{"production", 3}, {"staging", 4}}, &p);
    EXPECT_EQ(p.serving_version(), 3);
    EXPECT_EQ(p.created_at_unix(), 1'700'000'000);
    ASSERT_EQ(p.aliases_size(), 2);
    EXPECT_EQ(p.aliases().at("production"), 3);
    EXPECT_EQ(p.aliases().at("staging"), 4);
    EXPECT_EQ(p.has_intrinsics(), vision.has_value());
    EXPECT_EQ(p.has_marker(), vision.has_value());
    const Camera back = FromProto(p);
    EXPECT_EQ(back.id, "cam-1");
    EXPECT_EQ(back.cell_id, "cell-7");
    EXPECT_EQ(back.description, "left rail, ring light");
    EXPECT_EQ(back.boundaries_lux, (std::vector<double>{120, 240.5}));
    EXPECT_EQ(back.min_samples_per_range, 12u);
    ASSERT_EQ(back.vision.has_value(), vision.has_value());
    if (vision) ExpectSameVision(*back.vision, *vision);
  }
}

TEST(WireCamera, CameraFromProtoFillsTheDefaults) {
  v1::Camera p;
  p.set_id("cam-2");
  const Camera c = FromProto(p);
  EXPECT_EQ(c.boundaries_lux, Camera().boundaries_lux);
  EXPECT_EQ(c.min_samples_per_range, kDefaultMinSamplesPerRange);
  EXPECT_FALSE(c.vision);
  v1::Camera none;
  ToProto(Registered(std::nullopt), 0, {}, &none);
  EXPECT_EQ(none.serving_version(), 0);
  EXPECT_EQ(none.aliases_size(), 0);
}

TEST(WireCamera, CheckEnumsRefusesAnUndefinedDistortionModel) {
  v1::Camera p;
  EXPECT_TRUE(CheckEnums(p).ok());
  p.mutable_intrinsics()->set_distortion_model(v1::DISTORTION_MODEL_FISHEYE);
  EXPECT_TRUE(CheckEnums(p).ok());
  p.mutable_intrinsics()->set_distortion_model(static_cast<v1::DistortionModel>(7));
  const Status s = CheckEnums(p);
  EXPECT_EQ(s.code(), Code::kInvalidArgument);
  EXPECT_NE(s.message().find("distortion_model 7 is not defined"), std::string::npos)
      << s.message();
}

TEST(WireCamera, RunSetsEveryField) {
  luxpose::Run r;  // not testing::Test::Run
  r.id = 42;
  r.camera_id = "cam-1";
  r.meta = {"after the lamp swap", "rail-2.csv", "key-9"};
  r.created_at_unix = 1'700'000'123;
  r.samples = 41;
  r.lux_min = 26.5, r.lux_max = 250;
  r.measured_z_min_mm = 322.75, r.measured_z_max_mm = 1203.5;
  v1::Run p;
  ToProto(r, &p);
  EXPECT_EQ(p.id(), 42);
  EXPECT_EQ(p.camera_id(), "cam-1");
  EXPECT_EQ(p.note(), "after the lamp swap");
  EXPECT_EQ(p.source_file(), "rail-2.csv");
  EXPECT_EQ(p.idempotency_key(), "key-9");
  EXPECT_EQ(p.created_at_unix(), 1'700'000'123);
  EXPECT_EQ(p.samples(), 41);
  EXPECT_EQ(p.lux_min(), 26.5);
  EXPECT_EQ(p.lux_max(), 250);
  EXPECT_EQ(p.measured_z_min_mm(), 322.75);
  EXPECT_EQ(p.measured_z_max_mm(), 1203.5);
}

TEST(WireCamera, DeletionSetsTheCounts) {
  v1::DeleteCameraResponse p;
  ToProto(CameraDeletion{2, 82, 3}, &p);
  EXPECT_EQ(p.runs_deleted(), 2);
  EXPECT_EQ(p.samples_deleted(), 82);
  EXPECT_EQ(p.versions_deleted(), 3);
}

TEST(WireEvents, AliasMoveSetsEveryField) {
  v1::AliasState p;
  ToProto(AliasMove{"cam-1", "staging", 5, 4}, &p);
  EXPECT_EQ(p.camera_id(), "cam-1");
  EXPECT_EQ(p.alias(), "staging");
  EXPECT_EQ(p.version(), 5);
  EXPECT_EQ(p.previous_version(), 4);
}

TEST(WireEvents, EveryModelEventKindKeepsItsNumber) {
  const std::pair<ModelEvent::Kind, v1::ModelEvent::Kind> kinds[] = {
      {ModelEvent::kAliasCurrent, v1::ModelEvent::ALIAS_CURRENT},
      {ModelEvent::kAliasMoved, v1::ModelEvent::ALIAS_MOVED},
      {ModelEvent::kVersionCreated, v1::ModelEvent::VERSION_CREATED},
      {ModelEvent::kVersionDeleted, v1::ModelEvent::VERSION_DELETED},
      {ModelEvent::kCameraDeleted, v1::ModelEvent::CAMERA_DELETED},
      {ModelEvent::kExtrinsicsChanged, v1::ModelEvent::EXTRINSICS_CHANGED}};
  for (const auto& [kind, wire_kind] : kinds) {
    v1::ModelEvent p;
    ToProto(ModelEvent{kind, "cam-1", "production", 6, 5, 1'700'000'000'123}, &p);
    EXPECT_EQ(p.kind(), wire_kind) << kind;
    EXPECT_EQ(p.camera_id(), "cam-1");
    EXPECT_EQ(p.alias(), "production");
    EXPECT_EQ(p.version(), 6);
    EXPECT_EQ(p.previous_version(), 5);
    EXPECT_EQ(p.at_unix_ms(), 1'700'000'000'123);
  }
}

// A rotation of 90 degrees about z, exact in doubles, and a translation.
RigidTransform QuarterTurn(double scale) {
  RigidTransform t;
  t.rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  t.translation_mm = {100, -20.5, 3.25};
  t.scale = scale;
  return t;
}

Extrinsics Fitted() {
  Extrinsics e;
  e.id = 9;
  e.transform = QuarterTurn(1.02);
  e.source = "pairs";
  e.pairs = 12;
  e.rms_mm = 0.07, e.max_residual_mm = 0.15;
  e.set_by = "op-1";
  e.set_at_unix = 1'700'000'456;
  return e;
}

TEST(WireExtrinsics, TransformRoundTripsRowMajor) {
  v1::Extrinsics p;
  ToProto(Fitted(), &p);
  ASSERT_EQ(p.rotation_size(), 9);
  EXPECT_EQ(p.rotation(1), -1);  // row 0, column 1
  EXPECT_EQ(p.rotation(3), 1);   // row 1, column 0
  EXPECT_EQ(p.translation().y_mm(), -20.5);
  EXPECT_EQ(p.scale(), 1.02);
  EXPECT_NEAR(p.axis().z_mm(), 1, 1e-12);
  EXPECT_NEAR(p.angle_deg(), 90, 1e-9);
  EXPECT_EQ(p.source(), "pairs");
  EXPECT_EQ(p.source_kind(), v1::EXTRINSICS_SOURCE_PAIRS);
  EXPECT_EQ(p.pairs(), 12);
  EXPECT_EQ(p.rms_mm(), 0.07);
  EXPECT_EQ(p.max_residual_mm(), 0.15);
  EXPECT_EQ(p.id(), 9);
  EXPECT_EQ(p.set_by(), "op-1");
  EXPECT_EQ(p.set_at_unix(), 1'700'000'456);
  auto back = FromProto(p);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->rotation, QuarterTurn(1).rotation);
  EXPECT_EQ(back->translation_mm, QuarterTurn(1).translation_mm);
  EXPECT_EQ(back->scale, 1.02);
}

TEST(WireExtrinsics, ScaleZeroIsOneAndTheRotationNeedsNineNumbers) {
  v1::Extrinsics p;
  ToProto(Fitted(), &p);
  p.set_scale(0);
  EXPECT_EQ(FromProto(p)->scale, 1);
  p.mutable_rotation()->RemoveLast();
  auto refused = FromProto(p);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), Code::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("9 numbers (3x3, row-major); got 8"),
            std::string::npos)
      << refused.status().message();
}

TEST(WireExtrinsics, ChangeCarriesTheExtrinsicsUnlessCleared) {
  for (bool cleared : {false, true}) {
    ExtrinsicsChange c{31, cleared, true, Fitted()};
    v1::ExtrinsicsChange p;
    ToProto(c, &p);
    EXPECT_EQ(p.id(), 31);
    EXPECT_EQ(p.cleared(), cleared);
    EXPECT_TRUE(p.rolled_back());
    EXPECT_EQ(p.has_extrinsics(), !cleared);
    if (!cleared) {
      EXPECT_EQ(p.extrinsics().source(), "pairs");
    }
    EXPECT_EQ(p.set_by(), "op-1");
    EXPECT_EQ(p.set_at_unix(), 1'700'000'456);
  }
}

TEST(WireExtrinsics, PointPairsFromProtoKeepTheirOrder) {
  v1::PointPairs p;
  for (int i = 0; i < 2; ++i) {
    v1::PointPair* q = p.add_pairs();
    q->set_camera_x_mm(1 + i), q->set_camera_y_mm(2 + i), q->set_camera_z_mm(300 + i);
    q->set_robot_x_mm(-1 - i), q->set_robot_y_mm(-2 - i), q->set_robot_z_mm(-300 - i);
  }
  const std::vector<PointPair> pairs = FromProto(p);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[1].camera_mm, Eigen::Vector3d(2, 3, 301));
  EXPECT_EQ(pairs[1].robot_mm, Eigen::Vector3d(-2, -3, -301));
  EXPECT_TRUE(FromProto(v1::PointPairs()).empty());
}

v1::Prediction CameraFrameAnswer(double confidence) {
  v1::Prediction p;
  p.set_x_mm(1), p.set_y_mm(2), p.set_z_mm(300);
  p.set_x_sd_mm(1), p.set_y_sd_mm(2), p.set_z_sd_mm(3);
  p.set_confidence(confidence);
  p.set_z_lo_mm(290), p.set_z_hi_mm(310);
  return p;
}

// The position, its covariance R diag(sd²) Rᵀ and the ends of the z interval, mapped.
TEST(WireExtrinsics, RobotFrameMapsPositionCovarianceAndInterval) {
  Extrinsics e = Fitted();
  e.transform.scale = 1;
  v1::Prediction p = CameraFrameAnswer(0.95);
  AddRobotFrame(e, &p);
  AddRobotFrame(e, &p);  // again: the covariance is replaced, not appended
  EXPECT_EQ(p.robot_x_mm(), 98);
  EXPECT_EQ(p.robot_y_mm(), -19.5);
  EXPECT_EQ(p.robot_z_mm(), 303.25);
  const std::vector<double> cov(p.robot_covariance_mm2().begin(),
                                p.robot_covariance_mm2().end());
  EXPECT_EQ(cov, (std::vector<double>{4, 0, 0, 0, 1, 0, 0, 0, 9}));
  EXPECT_EQ(p.robot_z_lo().z_mm(), 293.25);
  EXPECT_EQ(p.robot_z_hi().z_mm(), 313.25);
  EXPECT_EQ(p.robot_z_hi().x_mm(), 98);
  EXPECT_EQ(p.extrinsics_id(), 9);
  // Without an interval there are no interval ends.
  p.set_confidence(0);
  AddRobotFrame(e, &p);
  EXPECT_FALSE(p.has_robot_z_lo());
  EXPECT_FALSE(p.has_robot_z_hi());
  EXPECT_TRUE(p.has_robot_x_mm());
}

TEST(WireVision, FrameFromProtoViewsRawOrEncodedBytes) {
  v1::Frame raw;
  raw.mutable_raw()->set_width(4);
  raw.mutable_raw()->set_height(2);
  raw.mutable_raw()->set_channels(1);
  raw.mutable_raw()->set_pixels("01234567");
  const vision::FrameView r = FromProto(raw);
  EXPECT_TRUE(r.encoded.empty());
  EXPECT_EQ(r.width, 4);
  EXPECT_EQ(r.height, 2);
  EXPECT_EQ(r.channels, 1);
  EXPECT_EQ(r.pixels, "01234567");
  EXPECT_EQ(r.pixels.data(), raw.raw().pixels().data());  // a view, not a copy
  v1::Frame png;
  png.set_encoded(std::string("\x89PNG\r\n", 6));
  const vision::FrameView e = FromProto(png);
  EXPECT_EQ(e.encoded, std::string("\x89PNG\r\n", 6));
  EXPECT_EQ(e.width, 0);
  EXPECT_TRUE(e.pixels.empty());
}

vision::MarkerPose Pose(int id, bool tracked) {
  vision::MarkerPose m;
  m.id = id;
  m.x_mm = -12.5, m.y_mm = 30.25, m.z_mm = 480.5;
  m.rvec[0] = 0.1, m.rvec[1] = -0.2, m.rvec[2] = 3.0;
  m.reprojection_px = 0.35;
  m.ambiguity = 0.4;
  m.side_px = 88.5;
  m.tracked = tracked;
  m.flip_corrected = true;
  return m;
}

TEST(WireVision, MarkerPoseSetsEveryField) {
  v1::MarkerDetection p;
  ToProto(Pose(7, true), &p);
  EXPECT_EQ(p.id(), 7);
  EXPECT_EQ(p.x_mm(), -12.5);
  EXPECT_EQ(p.y_mm(), 30.25);
  EXPECT_EQ(p.z_mm(), 480.5);
  EXPECT_EQ(p.rx(), 0.1);
  EXPECT_EQ(p.ry(), -0.2);
  EXPECT_EQ(p.rz(), 3.0);
  EXPECT_EQ(p.reprojection_px(), 0.35);
  EXPECT_EQ(p.ambiguity(), 0.4);
  EXPECT_EQ(p.side_px(), 88.5);
  EXPECT_TRUE(p.tracked());
  EXPECT_TRUE(p.flip_corrected());
}

// Found: some marker is one the camera tracks.
TEST(WireVision, DetectionIsFoundOnlyWithATrackedMarker) {
  vision::Detection d;
  d.markers = {Pose(3, false), Pose(7, true)};
  d.rejected_candidates = 5;
  v1::DetectResponse p;
  ToProto(d, &p);
  ASSERT_EQ(p.markers_size(), 2);
  EXPECT_EQ(p.markers(0).id(), 3);
  EXPECT_EQ(p.markers(1).id(), 7);
  EXPECT_EQ(p.rejected_candidates(), 5);
  EXPECT_TRUE(p.found());
  d.markers.pop_back();
  v1::DetectResponse untracked;
  ToProto(d, &untracked);
  EXPECT_FALSE(untracked.found());
  EXPECT_EQ(untracked.markers_size(), 1);
}

}  // namespace
}  // namespace luxpose::wire
