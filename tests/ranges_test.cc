// Light ranges on calibration data made by the rig simulator: several runs of one camera
// give every light range enough rail stops for per-range models to beat the simple
// regression held out, while one run is too small for them and the simple model serves.
//
// The rig's lighting (rig/render.cc) clips the white quiet zone from 100 lux up (its
// white level reaches 255 there; the comment in render.h still says 150): the marker then
// reads too far, by more the brighter the light and the farther the marker, and the
// growth slows towards 300 lux. At z = 900 mm, averaged over three frames, it read about
// 12-17 mm too far from 40 to 100 lux, 24 at 120, 40 at 160, 51 at 200 and 62 at 300.
// One linear model in lux cannot follow that bend; a model per light range can, given
// the stops to fit it.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "model/trainer.h"
#include "rig/render.h"
#include "vision/detector.h"
#include "vision/stop.h"

namespace luxpose {
namespace {

// The camera's fixed boundaries: its default ones (Camera::boundaries_lux). They fit the
// rig: 100 lux is where the quiet zone starts to clip, and above 200 lux the error grows
// with light at a third or less of its rate just above 100.
const std::vector<double> kCameraBoundaries = {100, 200};

// The rail program of every run: z from 300 to 900 mm in steps of 50, the marker on the
// optical axis. Not nearer: at 250 mm about one frame in sixteen of this 640x480 camera
// reads 275.7 mm (a square 9% smaller than the marker, fitted to 0.04 px), a detector
// problem of its own that a median of three frames does not always remove.
constexpr double kRailStartMm = 300;
constexpr double kRailStepMm = 50;
constexpr int kRailStops = 13;
// Settled frames per stop, aggregated as the server aggregates a stop's frames.
constexpr int kFramesPerStop = 3;
constexpr double kLuxMin = 40;
constexpr double kLuxMax = 300;
constexpr int kRuns = 6;

rig::RigScene Scene() {
  rig::RigScene s;
  s.intrinsics = {1000, 1000, 320, 240, {}, 640, 480};
  return s;
}

VisionConfig ConfigOf(const rig::RigScene& s) {
  VisionConfig v;
  v.intrinsics = s.intrinsics;
  v.marker.dictionary = s.dictionary;
  v.marker.side_mm = s.marker_mm;
  return v;
}

// One calibration run: every stop of the rail program under a light of its own, the
// lux of the stops spread evenly over kLuxMin..kLuxMax (one in each of kRailStops equal
// bins, placed at random within it) and shuffled over the stops, so that every run
// covers low to high light in a different order. Each stop is measured from
// kFramesPerStop frames by vision::AggregateStop (the median); a stop where the marker
// is not found gives no sample.
//
// Stop ids are distinct per run and rail position (run * kRailStops + position): runs at
// the same rail position are separate measurements, with their own frames, noise and
// light, so cross-validation holds out one measurement at a time. The test of several
// runs also checks the stricter grouping by rail position, which is what training on
// the server does with runs whose stops are numbered within each run.
std::vector<Sample> SimulateRun(int run) {
  rig::RigScene scene = Scene();
  auto detector = vision::MarkerDetector::Make(ConfigOf(scene));
  EXPECT_TRUE(detector.ok()) << detector.status().ToString();
  if (!detector.ok()) return {};
  cv::RNG rng(run + 1);
  std::vector<double> lux(kRailStops);
  for (int i = 0; i < kRailStops; ++i)
    lux[i] = kLuxMin + (kLuxMax - kLuxMin) * (i + rng.uniform(0.0, 1.0)) / kRailStops;
  cv::randShuffle(lux, 1.0, &rng);

  std::vector<Sample> samples;
  for (int i = 0; i < kRailStops; ++i) {
    double z = kRailStartMm + i * kRailStepMm;
    std::vector<vision::Detection> detections;
    for (int f = 0; f < kFramesPerStop; ++f) {
      cv::Mat frame = rig::RenderFrame(scene, {0, 0, z}, rig::Light{lux[i]}, rng);
      auto detection = (*detector)->Detect(frame);
      EXPECT_TRUE(detection.ok()) << detection.status().ToString();
      if (detection.ok()) detections.push_back(*std::move(detection));
    }
    auto pose =
        vision::AggregateStop(detections, kFramesPerStop, vision::Settling::kNone);
    if (!pose.ok()) continue;
    Sample s;
    s.measured = {pose->x_mm, pose->y_mm, pose->z_mm, lux[i]};
    s.detection = pose->stats;
    s.true_z_mm = z;
    s.stop = run * kRailStops + i;
    samples.push_back(s);
  }
  return samples;
}

// The runs 0..kRuns-1 of the camera, one after the other.
std::vector<Sample> SimulateRuns() {
  std::vector<Sample> all;
  for (int run = 0; run < kRuns; ++run) {
    std::vector<Sample> s = SimulateRun(run);
    all.insert(all.end(), s.begin(), s.end());
  }
  return all;
}

TrainOptions CameraOptions() {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make(kCameraBoundaries);
  return o;
}

const MethodSummary& SummaryOf(const ModelVersion& m, Method method) {
  for (const MethodSummary& s : m.methods) {
    if (s.method == method) return s;
  }
  ADD_FAILURE() << "no summary of method " << MethodName(method);
  static const MethodSummary none;
  return none;
}

const MethodSummary& Served(const ModelVersion& m) { return SummaryOf(m, m.method); }

std::string Join(const std::vector<double>& boundaries) {
  std::string out;
  for (double b : boundaries) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.1f", out.empty() ? "" : ",", b);
    out += buf;
  }
  return out.empty() ? "-" : out;
}

void PrintModel(const char* title, const ModelVersion& m) {
  std::printf("%s: %zu samples, %d folds (%s), raw MAE %.2f mm\n", title, m.sample_count,
              m.holdout.folds, m.holdout.scheme.c_str(), m.raw.mae_mm);
  std::printf("  %-6s %-20s %-18s %8s %8s %8s\n", "method", "features", "boundaries",
              "in", "held", "nested");
  for (const Candidate& c : m.candidates) {
    std::printf("  %-6s %-20s %-18s %8.2f %8.2f %8.2f %s%s\n", MethodName(c.method),
                c.features.ToString().c_str(), Join(c.boundaries).c_str(),
                c.in_sample.mae_mm, c.holdout.mae_mm, c.nested.mae_mm,
                c.chosen ? "chosen" : "", c.served ? " served" : "");
  }
  for (const MethodSummary& s : m.methods) {
    std::printf("  method %-6s nested MAE %6.2f mm over %3zu samples (%s; %s)\n",
                MethodName(s.method), s.nested.mae_mm, s.nested.samples,
                s.features.ToString().c_str(), Join(s.boundaries).c_str());
  }
  std::printf("  served %s, boundaries %s\n", MethodName(m.method),
              Join(m.light_ranges.boundaries()).c_str());
}

void ExpectSameFigures(const Figures& a, const Figures& b, const std::string& what) {
  EXPECT_EQ(a.samples, b.samples) << what;
  EXPECT_EQ(a.mae_mm, b.mae_mm) << what;
  EXPECT_EQ(a.rmse_mm, b.rmse_mm) << what;
  EXPECT_EQ(a.r2, b.r2) << what;
}

// Every choice and figure of two trainings, bit for bit.
void ExpectSameModel(const ModelVersion& a, const ModelVersion& b) {
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.light_ranges.boundaries(), b.light_ranges.boundaries());
  EXPECT_EQ(a.features, b.features);
  ExpectSameFigures(a.holdout.nested, b.holdout.nested, "served nested");
  ExpectSameFigures(a.ranged, b.ranged, "served in-sample");
  ASSERT_EQ(a.ranges.size(), b.ranges.size());
  for (size_t k = 0; k < a.ranges.size(); ++k) {
    ASSERT_EQ(a.ranges[k].fit.has_value(), b.ranges[k].fit.has_value());
    if (!a.ranges[k].fit) continue;
    const Coefficients &ca = a.ranges[k].fit->coef, &cb = b.ranges[k].fit->coef;
    EXPECT_EQ(ca.intercept, cb.intercept) << "range " << k;
    EXPECT_EQ(ca.x, cb.x) << "range " << k;
    EXPECT_EQ(ca.y, cb.y) << "range " << k;
    EXPECT_EQ(ca.z, cb.z) << "range " << k;
    EXPECT_EQ(ca.lux, cb.lux) << "range " << k;
    EXPECT_EQ(ca.z2, cb.z2) << "range " << k;
    EXPECT_EQ(ca.lux_z, cb.lux_z) << "range " << k;
  }
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    const Candidate &ca = a.candidates[i], &cb = b.candidates[i];
    std::string what = std::string(MethodName(ca.method)) + " " + ca.features.ToString();
    EXPECT_EQ(ca.boundaries, cb.boundaries) << what;
    EXPECT_EQ(ca.chosen, cb.chosen) << what;
    EXPECT_EQ(ca.served, cb.served) << what;
    ExpectSameFigures(ca.in_sample, cb.in_sample, what + " in-sample");
    ExpectSameFigures(ca.holdout, cb.holdout, what + " held out");
    ExpectSameFigures(ca.nested, cb.nested, what + " nested");
  }
  ASSERT_EQ(a.methods.size(), b.methods.size());
  for (size_t i = 0; i < a.methods.size(); ++i) {
    EXPECT_EQ(a.methods[i].boundaries, b.methods[i].boundaries);
    EXPECT_EQ(a.methods[i].features, b.methods[i].features);
    ExpectSameFigures(a.methods[i].nested, b.methods[i].nested,
                      MethodName(a.methods[i].method));
  }
}

// A per-range method serves and beats the simple model held out by more than kMargin,
// and the camera's fixed ranges beat it too, over the same samples. Over eight other
// seeds of this simulation the served method's nested MAE was 55-79% of simple's and the
// fixed ranges' 55-81%; with four runs instead of six, simple still served on three of
// those seeds.
TEST(RangesOnSimulatedRuns, SeveralRunsServeRangesThatBeatTheSimpleModel) {
  constexpr double kMargin = 0.15;
  constexpr double kFixedMargin = 0.10;
  const std::vector<Sample> samples = SimulateRuns();
  ASSERT_GE(samples.size(), static_cast<size_t>(kRuns * kRailStops - 2));
  auto model = TrainModel(samples, CameraOptions());
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  PrintModel("several runs, held out by stop", *model);

  const MethodSummary& simple = SummaryOf(*model, Method::kSimple);
  const MethodSummary& fixed = SummaryOf(*model, Method::kFixed);
  const MethodSummary& served = Served(*model);
  EXPECT_NE(model->method, Method::kSimple);
  EXPECT_EQ(simple.nested.samples, samples.size());
  EXPECT_EQ(fixed.nested.samples, samples.size());
  EXPECT_EQ(served.nested.samples, samples.size());
  EXPECT_LT(served.nested.mae_mm, (1 - kMargin) * simple.nested.mae_mm);
  EXPECT_LT(fixed.nested.mae_mm, (1 - kFixedMargin) * simple.nested.mae_mm);
  EXPECT_LT(model->holdout.nested.mae_mm, model->holdout.raw.mae_mm / 5);

  // The boundary search and every choice are deterministic: trained again on the same
  // samples, the same model. (Checked here rather than in a test of its own, which would
  // render the runs again in a process of its own.)
  auto again = TrainModel(samples, CameraOptions());
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  ExpectSameModel(*model, *again);

  // Held out by rail position (every run's measurement at a position left out at once),
  // a per-range method still serves and still beats simple by the margin (61-83% over
  // the eight seeds). The fixed ranges alone do not always: 85% on one of those seeds.
  std::vector<Sample> by_position = samples;
  for (Sample& s : by_position) s.stop = *s.stop % kRailStops;
  auto strict = TrainModel(by_position, CameraOptions());
  ASSERT_TRUE(strict.ok()) << strict.status().ToString();
  PrintModel("several runs, held out by rail position", *strict);
  EXPECT_EQ(strict->holdout.folds, kRailStops);
  EXPECT_NE(strict->method, Method::kSimple);
  EXPECT_EQ(Served(*strict).nested.samples, samples.size());
  EXPECT_LT(Served(*strict).nested.mae_mm,
            (1 - kMargin) * SummaryOf(*strict, Method::kSimple).nested.mae_mm);
}

// One run puts three to five stops into each of the camera's ranges, fewer than
// min_samples_per_range, so the fixed ranges cannot be fitted, and the search finds no
// split that pays for its coefficients: the simple model serves. It did on all nine
// seeds tried.
TEST(RangesOnSimulatedRuns, OneRunServesTheSimpleModel) {
  std::vector<Sample> samples = SimulateRun(0);
  ASSERT_GE(samples.size(), static_cast<size_t>(kRailStops - 1));
  auto model = TrainModel(samples, CameraOptions());
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  PrintModel("one run", *model);

  const MethodSummary& simple = SummaryOf(*model, Method::kSimple);
  EXPECT_EQ(model->method, Method::kSimple);
  EXPECT_TRUE(model->light_ranges.boundaries().empty());
  EXPECT_EQ(simple.nested.samples, samples.size());
  EXPECT_LT(SummaryOf(*model, Method::kFixed).nested.samples, samples.size());
  EXPECT_TRUE(SummaryOf(*model, Method::kAuto).boundaries.empty());
}

}  // namespace
}  // namespace luxpose
