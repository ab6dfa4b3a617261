// MarkerTracker on 1080p video of a moving marker: the same markers and poses as a full
// search of every frame, with most frames searched only around the last markers.
#include "vision/tracker.h"

#include <gtest/gtest.h>

#include "rig/render.h"
#include "vision/detector.h"

namespace luxpose {
namespace {

using rig::Light;
using rig::RigScene;

RigScene Scene1080() {
  RigScene s;
  s.intrinsics = {1000, 1000, 960, 540, 0, 0, 0, 0, 0, 1920, 1080};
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
      const vision::MarkerPose &a = tracked->markers[0], &b = full->markers[0];
      EXPECT_EQ(a.id, b.id);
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

}  // namespace
}  // namespace luxpose
