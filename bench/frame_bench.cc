// Detection plus pose per frame, ours next to bare cv::aruco::detectMarkers (default
// parameters, then solvePnP IPPE_SQUARE on its corners) on the same rig frames (markers
// at 300..900 mm under 80 and 200 lux), at three frame sizes. Each reports how often the
// marker was found and the mean |z - true z| of the poses against the rig's ground
// truth.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>

#include "rig/render.h"
#include "vision/detector.h"

namespace luxpose {
namespace {

struct Frames {
  rig::RigScene scene;
  std::vector<cv::Mat> images;
  std::vector<double> true_z;
};

const Frames& FramesOf(int width, int height) {
  static std::map<int, Frames> cache;
  Frames& f = cache[width];
  if (f.images.empty()) {
    f.scene.intrinsics = {1000, 1000, width / 2.0, height / 2.0, {}, width, height};
    cv::RNG rng(11);
    for (double z : {300.0, 500.0, 700.0, 900.0}) {
      for (double lux : {80.0, 200.0}) {
        f.images.push_back(rig::RenderFrame(f.scene, {0, 0, z}, {lux}, rng));
        f.true_z.push_back(z);
      }
    }
  }
  return f;
}

// Found ratio and mean absolute z error over the frames where a marker was found.
struct Accuracy {
  size_t frames = 0, found = 0;
  double abs_z = 0;
  void Add(bool hit, double z, double truth) {
    ++frames;
    if (!hit) return;
    ++found;
    abs_z += std::abs(z - truth);
  }
  void Report(benchmark::State& state) const {
    state.counters["found_ratio"] = frames ? static_cast<double>(found) / frames : 0;
    state.counters["z_mae_mm"] = found ? abs_z / found : 0;
  }
};

// Our detector on a camera that tracks any marker (every frame searched whole), or
// that lists the ids it tracks, as a robot cell does (the half-resolution search first).
void RunOurs(benchmark::State& state, std::vector<int> tracked_ids) {
  const Frames& f =
      FramesOf(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  VisionConfig config;
  config.intrinsics = f.scene.intrinsics;
  config.marker.side_mm = f.scene.marker_mm;
  config.marker.ids = std::move(tracked_ids);
  auto detector = *vision::MarkerDetector::Make(config);
  size_t i = 0;
  Accuracy acc;
  for (auto _ : state) {
    size_t k = i++ % f.images.size();
    auto d = detector->Detect(f.images[k]);
    const vision::MarkerPose* p = d->FirstTracked();
    acc.Add(p != nullptr, p ? p->z_mm : 0, f.true_z[k]);
  }
  acc.Report(state);
}

void BM_Ours(benchmark::State& state) { RunOurs(state, {}); }
void BM_OursListedIds(benchmark::State& state) { RunOurs(state, {0}); }

void BM_ArucoBare(benchmark::State& state) {
  const Frames& f =
      FramesOf(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250);
  auto params = cv::aruco::DetectorParameters::create();
  const Intrinsics& in = f.scene.intrinsics;
  cv::Mat camera = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  cv::Mat distortion = cv::Mat::zeros(1, 5, CV_64F);
  const float h = static_cast<float>(f.scene.marker_mm / 2);
  std::vector<cv::Point3f> object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  size_t i = 0;
  Accuracy acc;
  for (auto _ : state) {
    size_t k = i++ % f.images.size();
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(f.images[k], dict, corners, ids, params);
    double z = 0;
    if (!ids.empty()) {
      cv::Mat rvec, tvec;
      cv::solvePnP(object, corners[0], camera, distortion, rvec, tvec, false,
                   cv::SOLVEPNP_IPPE_SQUARE);
      z = tvec.at<double>(2);
    }
    acc.Add(!ids.empty(), z, f.true_z[k]);
  }
  acc.Report(state);
}

#define FRAME_SIZES Args({640, 480})->Args({1280, 720})->Args({1920, 1080})
BENCHMARK(BM_Ours)->FRAME_SIZES->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_OursListedIds)->FRAME_SIZES->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_ArucoBare)->FRAME_SIZES->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
}  // namespace luxpose

BENCHMARK_MAIN();
