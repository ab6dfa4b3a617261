// MarkerTracker on 1080p video of a moving marker: the same markers and poses as a full
// search of every frame, with most frames searched only around the last markers.
#include "vision/tracker.h"

#include <gtest/gtest.h>

#include <optional>

#include "rig/render.h"
#include "vision/detector.h"
#include "vision/flip_gate.h"

namespace luxpose {
namespace {

using rig::Light;
using rig::RigScene;

RigScene Scene1080() {
  RigScene s;
  s.intrinsics = {1000, 1000, 960, 540, {}, 1920, 1080};
  return s;
}

std::shared_ptr<const vision::MarkerDetector> DetectorOf(const RigScene& s,
                                                         std::vector<int> ids) {
  VisionConfig v;
  v.intrinsics = s.intrinsics;
  v.marker.side_mm = s.marker_mm;
  v.marker.ids = std::move(ids);
  return *vision::MarkerDetector::Make(v);
}

// Frame i of a marker sweeping across the view and away, under the rig's light.
cv::Mat MovingFrame(const RigScene& scene, int i, cv::RNG& rng) {
  rig::MarkerPlacement where{-150 + 5.0 * i, 40 * std::sin(i * 0.1), 450 + 4.0 * i};
  return rig::RenderFrame(scene, where, Light{120}, rng);
}

TEST(MarkerTracker, SameMarkersAndPosesAsAFullSearchOfEveryFrame) {
  RigScene scene = Scene1080();
  for (std::vector<int> ids : {std::vector<int>{}, std::vector<int>{0}}) {
    auto detector = DetectorOf(scene, ids);
    vision::MarkerTracker tracker;
    cv::RNG rng(4);
    constexpr int kFrames = 40;
    double worst = 0;
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat frame = MovingFrame(scene, i, rng);
      auto tracked = tracker.Detect("cam", *detector, frame);
      auto full = detector->Detect(frame);
      ASSERT_TRUE(tracked.ok() && full.ok());
      ASSERT_EQ(tracked->markers.size(), full->markers.size()) << "frame " << i;
      ASSERT_EQ(full->markers.size(), 1u) << "frame " << i;
      const vision::MarkerPose& a = tracked->markers[0];
      vision::MarkerPose b = full->markers[0];
      EXPECT_EQ(a.id, b.id);
      // A pose the flip gate switched is the full search's other solution.
      if (a.flip_corrected) b.SwapSolutions();
      for (double d : {a.x_mm - b.x_mm, a.y_mm - b.y_mm, a.z_mm - b.z_mm}) {
        worst = std::max(worst, std::abs(d));
      }
    }
    EXPECT_LE(worst, 0.1) << "ids listed: " << ids.size();
    EXPECT_EQ(tracker.frames(), kFrames);
    // The first frame, then one every kFullSearchEvery.
    EXPECT_LE(tracker.full_searches(),
              1 + kFrames / vision::MarkerTracker::kFullSearchEvery);
    std::cout << (ids.empty() ? "any marker" : "listed id") << ": "
              << tracker.full_searches() << " full searches in " << kFrames
              << " frames; poses within " << worst << " mm of a full search\n";
  }
}

// A marker that enters the view is found by the next full search at the latest, and a
// marker that leaves it makes the tracker search the whole frame at once.
TEST(MarkerTracker, AMarkerEnteringIsFoundAndALostOneSearchedFor) {
  RigScene scene = Scene1080(), other = Scene1080();
  other.marker_id = 5;
  auto detector = DetectorOf(scene, {});
  vision::MarkerTracker tracker;
  cv::RNG rng(8);
  auto frame_of = [&](bool second) {
    cv::Mat a = rig::RenderFrame(scene, {-100, 0, 500}, Light{120, true}, rng);
    if (!second) return a;
    cv::Mat b = rig::RenderFrame(other, {150, 50, 600}, Light{120, true}, rng);
    cv::Mat both;
    cv::min(a, b, both);
    return both;
  };
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(tracker.Detect("cam", *detector, frame_of(false))->markers.size(), 1u);
  int found_at = -1;
  for (int i = 0; i <= vision::MarkerTracker::kFullSearchEvery && found_at < 0; ++i) {
    if (tracker.Detect("cam", *detector, frame_of(true))->markers.size() == 2)
      found_at = i;
  }
  EXPECT_GE(found_at, 0);
  int full_before = tracker.full_searches();
  cv::Mat empty = rig::RenderFrame(scene, {0, 0, 500, false}, Light{120, true}, rng);
  EXPECT_TRUE(tracker.Detect("cam", *detector, empty)->markers.empty());
  EXPECT_EQ(tracker.full_searches(), full_before + 1);
}

vision::MarkerPose PoseWith(double ambiguity, cv::Vec3d rvec, cv::Vec3d other, double z) {
  vision::MarkerPose m;
  m.id = 3;
  m.z_mm = z;
  m.ambiguity = ambiguity;
  for (int k = 0; k < 3; ++k) m.rvec[k] = rvec[k];
  vision::PoseSolution o{0, 0, z + 2};
  for (int k = 0; k < 3; ++k) o.rvec[k] = other[k];
  m.other = o;
  return m;
}

TEST(FlipGate, TakesTheOtherSolutionOnlyWhenAmbiguousAndNearerTheLastOrientation) {
  const cv::Vec3d facing(CV_PI, 0, 0), left(CV_PI, 0.5, 0), right(CV_PI, -0.5, 0);
  vision::FlipGate gate;
  vision::Detection d;
  d.markers = {PoseWith(0.1, left, right, 500)};  // clear: sets the reference
  EXPECT_EQ(gate.Apply(d), 0);
  d.markers = {PoseWith(0.9, right, left, 500)};  // ambiguous and flipped: switched
  EXPECT_EQ(gate.Apply(d), 1);
  EXPECT_TRUE(d.markers[0].flip_corrected);
  EXPECT_NEAR(d.markers[0].rvec[1], 0.5, 1e-12);
  EXPECT_EQ(d.markers[0].z_mm, 502);  // the other solution's position too
  EXPECT_EQ(d.markers[0].other->z_mm, 500);
  d.markers = {PoseWith(0.9, left, right, 500)};  // ambiguous, continuous: kept
  EXPECT_EQ(gate.Apply(d), 0);
  d.markers = {PoseWith(0.1, right, left, 500)};  // clear: a real turn, kept
  EXPECT_EQ(gate.Apply(d), 0);
  EXPECT_FALSE(d.markers[0].flip_corrected);
  d.markers = {PoseWith(0.9, right, left, 500)};  // and now the reference
  EXPECT_EQ(gate.Apply(d), 0);
  d.markers = {};  // lost: forgotten
  gate.Apply(d);
  d.markers = {PoseWith(0.9, left, right, 500)};
  EXPECT_EQ(gate.Apply(d), 0);
  const double none[3] = {0, 0, 0}, turned[3] = {0, 0.5, 0};
  EXPECT_NEAR(vision::FlipGate::AngleDeg(none, turned), 0.5 * 180 / CV_PI, 1e-9);
  EXPECT_NEAR(vision::FlipGate::AngleDeg(facing.val, facing.val), 0, 1e-6);
}

struct Jumps {
  int raw = 0, gated = 0, flips_corrected = 0;
};

// Frame-to-frame orientation jumps over 10 degrees in a 60-frame stream of a marker
// turned by `yaw_deg`, slowly moving away from `z_mm`: each frame detected alone, and
// through a tracker (with its flip gate).
Jumps OrientationJumps(double marker_mm, double yaw_deg, double z_mm, double lux) {
  RigScene scene;
  scene.intrinsics = {1000, 1000, 640, 360, {}, 1280, 720};
  scene.marker_mm = marker_mm;
  scene.yaw_deg = yaw_deg;
  auto detector = DetectorOf(scene, {0});
  vision::MarkerTracker tracker;
  cv::RNG rng(9);
  Jumps jumps;
  std::optional<vision::MarkerPose> last_raw, last_gated;
  for (int i = 0; i < 60; ++i) {
    cv::Mat frame = rig::RenderFrame(scene, {10, 0, z_mm + 0.5 * i}, Light{lux}, rng);
    auto raw = detector->Detect(frame);
    auto gated = tracker.Detect("cam", *detector, frame);
    EXPECT_TRUE(raw.ok() && gated.ok());
    if (raw->markers.size() != 1 || gated->markers.size() != 1) continue;
    const auto &r = raw->markers[0], &g = gated->markers[0];
    if (last_raw && vision::FlipGate::AngleDeg(r.rvec, last_raw->rvec) > 10) ++jumps.raw;
    if (last_gated && vision::FlipGate::AngleDeg(g.rvec, last_gated->rvec) > 10)
      ++jumps.gated;
    last_raw = r;
    last_gated = g;
  }
  jumps.flips_corrected = tracker.flips_corrected();
  std::printf(
      "%g mm marker, yaw %g deg, %g mm, %g lux: orientation jumps > 10 deg %d "
      "alone, %d tracked; %d flips corrected\n",
      marker_mm, yaw_deg, z_mm, lux, jumps.raw, jumps.gated, jumps.flips_corrected);
  return jumps;
}

// A marker of 40 px seen nearly head-on in dim light: its two poses are hard to tell
// apart, and frame by frame the chosen one flips. Through the tracker most jumps go
// (what is left is the orientation noise of so small a marker); a large marker turned
// well away from the camera is never touched.
TEST(FlipGate, AStreamOfAnAmbiguousMarkerKeepsItsOrientation) {
  Jumps ambiguous = OrientationJumps(40, 5, 1000, 100);
  EXPECT_GE(ambiguous.raw, 10);
  EXPECT_LE(4 * ambiguous.gated, ambiguous.raw);
  EXPECT_GT(ambiguous.flips_corrected, 0);
  Jumps clear = OrientationJumps(40, 30, 600, 150);
  EXPECT_EQ(clear.raw, 0);
  EXPECT_EQ(clear.gated, 0);
  EXPECT_EQ(clear.flips_corrected, 0);
}

}  // namespace
}  // namespace luxpose
