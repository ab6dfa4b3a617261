// Detection plus pose per frame, ours next to bare cv::aruco::detectMarkers on the same
// rig frames (markers at 300..900 mm under 80 and 200 lux), at three frame sizes.
#include <benchmark/benchmark.h>

#include <map>
#include <opencv2/aruco.hpp>

#include "rig/render.h"
#include "server/vision/detector.h"

namespace luxpose {
namespace {

struct Frames {
  rig::RigScene scene;
  std::vector<cv::Mat> images;
};

const Frames& FramesOf(int width, int height) {
  static std::map<int, Frames> cache;
  Frames& f = cache[width];
  if (f.images.empty()) {
    f.scene.intrinsics = {1000, 1000, width / 2.0, height / 2.0, 0,     0,
                          0,    0,    0,           width,        height};
    cv::RNG rng(11);
    for (double z : {300.0, 500.0, 700.0, 900.0}) {
      for (double lux : {80.0, 200.0}) {
        f.images.push_back(rig::RenderFrame(f.scene, {0, 0, z}, {lux}, rng));
      }
    }
  }
  return f;
}

void BM_Ours(benchmark::State& state) {
  const Frames& f =
      FramesOf(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  VisionConfig config;
  config.intrinsics = f.scene.intrinsics;
  config.marker.side_mm = 40;
  auto detector = *vision::MarkerDetector::Make(config);
  size_t i = 0, found = 0;
  for (auto _ : state) {
    auto d = detector->Detect(f.images[i++ % f.images.size()]);
    found += d->FirstTracked() != nullptr;
  }
  state.counters["found_ratio"] = static_cast<double>(found) / state.iterations();
}

void BM_ArucoBare(benchmark::State& state) {
  const Frames& f =
      FramesOf(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250);
  auto params = cv::aruco::DetectorParameters::create();
  size_t i = 0, found = 0;
  for (auto _ : state) {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(f.images[i++ % f.images.size()], dict, corners, ids, params);
    found += !ids.empty();
  }
  state.counters["found_ratio"] = static_cast<double>(found) / state.iterations();
}

#define FRAME_SIZES Args({640, 480})->Args({1280, 720})->Args({1920, 1080})
BENCHMARK(BM_Ours)->FRAME_SIZES->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_ArucoBare)->FRAME_SIZES->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
}  // namespace luxpose

BENCHMARK_MAIN();
