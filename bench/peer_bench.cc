// Detectors side by side on the same rig frames, in one process and one run: luxpose's
// detector against bare OpenCV ArUco, ArUco with its own subpixel corner refinement and
// bare libapriltag. Markers on a rail at 220..1060 mm, at 720p and 1080p, on ideal
// frames (geometry only), on frames under the rig's light model, and on ideal frames
// degraded: darkened, noised, blurred, JPEG-compressed. For each detector and row:
// detection rate (the marker's own id found), raw z MAE against the rig's truth, and
// the median time per frame; each as a ratio to bare ArUco on the same frames.
//
//   luxpose-bench-peers [--stops N] [--reps R]
//                       [--only aruco|apriltag|size|tilt|anyid|video|memory]
//                       [--video-frames N] [--memory-cameras N] [--tilt-step DEG]
//                       [--out FILE.json]
//
// Then recall by size (eight markers of 16 to 32 px a frame), tilt (0 to 70 degrees,
// against bare ArUco and subpix) and any id allowed (1080p and 2160p, OpenCV on two
// threads, against bare ArUco). Then video: a moving marker at 1080p through the stream's
// MarkerTracker, next to a full search and bare ArUco per frame. Memory, measured first
// in a fresh process: the resident size N tag36h11 cameras add (luxpose's detectors,
// which share one decode table per family) next to N bare libapriltag detectors, each
// with its family and table as libapriltag's examples make them.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <tuple>

extern "C" {
#include <apriltag/apriltag.h>
}
#include <unistd.h>

#include "model/median.h"
#include "rig/render.h"
#include "rig/scenes.h"
#include "vision/apriltag_finder.h"
#include "vision/detector.h"
#include "vision/dictionary.h"
#include "vision/tracker.h"

namespace luxpose {
namespace {

using Corners = std::vector<cv::Point2f>;

struct Degradation {
  std::string name;
  std::function<cv::Mat(const cv::Mat&, cv::RNG&)> apply;
};

cv::Mat Scale(const cv::Mat& in, double gain) {
  cv::Mat out;
  in.convertTo(out, CV_8U, gain);
  return out;
}

cv::Mat Noise(const cv::Mat& in, double sigma, cv::RNG& rng) {
  cv::Mat noise(in.size(), CV_32F), f;
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  in.convertTo(f, CV_32F);
  f += noise;
  f.convertTo(f, CV_8U);
  return f;
}

// "Blur N px": a Gaussian of sigma N / 2, a spot about N px across.
cv::Mat Blur(const cv::Mat& in, double px) {
  cv::Mat out;
  cv::GaussianBlur(in, out, cv::Size(0, 0), px / 2);
  return out;
}

cv::Mat Jpeg(const cv::Mat& in, int quality) {
  std::vector<uchar> bytes;
  cv::imencode(".jpg", in, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  return cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
}

std::vector<Degradation> Degradations() {
  return {
      {"ideal", [](const cv::Mat& m, cv::RNG&) { return m.clone(); }},
      {"dark x0.3", [](const cv::Mat& m, cv::RNG&) { return Scale(m, 0.3); }},
      {"dark x0.15", [](const cv::Mat& m, cv::RNG&) { return Scale(m, 0.15); }},
      {"noise 8", [](const cv::Mat& m, cv::RNG& r) { return Noise(m, 8, r); }},
      {"noise 16", [](const cv::Mat& m, cv::RNG& r) { return Noise(m, 16, r); }},
      {"blur 3", [](const cv::Mat& m, cv::RNG&) { return Blur(m, 3); }},
      {"blur 5", [](const cv::Mat& m, cv::RNG&) { return Blur(m, 5); }},
      {"jpeg 20", [](const cv::Mat& m, cv::RNG&) { return Jpeg(m, 20); }},
  };
}

struct Frame {
  cv::Mat image;
  double true_z = 0;
};

// One rail run: `stops` stops from 220 to 1060 mm, the marker wandering a little
// across the image. `lux` < 0: ideal frames, else the rig's light model at that lux.
std::vector<Frame> RailFrames(const rig::RigScene& scene, int stops, double lux) {
  std::vector<Frame> frames;
  cv::RNG rng(17);
  for (int i = 0; i < stops; ++i) {
    double z = 220 + (1060 - 220) * i / std::max(1, stops - 1);
    rig::MarkerPlacement where{30 * std::sin(i * 0.7), 20 * std::cos(i * 0.9), z};
    rig::Light light{lux < 0 ? 150 : lux, lux < 0};
    frames.push_back({rig::RenderFrame(scene, where, light, rng), z});
  }
  return frames;
}

// A detector under test: the z of marker `id` in a frame, if it found it.
using Peer = std::function<std::optional<double>(const cv::Mat&)>;

struct PoseFromCorners {
  cv::Mat camera;
  std::vector<cv::Point3f> object;
  PoseFromCorners(const Intrinsics& in, double side_mm) {
    camera = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
    float h = static_cast<float>(side_mm / 2);
    object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  }
  double Z(const Corners& c) const {
    cv::Mat rvec, tvec;
    cv::solvePnP(object, c, camera, cv::Mat::zeros(1, 5, CV_64F), rvec, tvec, false,
                 cv::SOLVEPNP_IPPE_SQUARE);
    return tvec.at<double>(2);
  }
};

Peer Ours(const rig::RigScene& scene) {
  VisionConfig config;
  config.intrinsics = scene.intrinsics;
  config.marker.dictionary = scene.dictionary;
  config.marker.side_mm = scene.marker_mm;
  config.marker.ids = {scene.marker_id};
  auto detector = *vision::MarkerDetector::Make(config);
  return [detector](const cv::Mat& image) -> std::optional<double> {
    auto d = detector->Detect(image);
    const vision::MarkerPose* m = d.ok() ? d->FirstTracked() : nullptr;
    if (m == nullptr) return std::nullopt;
    return m->z_mm;
  };
}

Peer Aruco(const rig::RigScene& scene, int aruco_dictionary, bool subpixel) {
  auto dict = cv::aruco::getPredefinedDictionary(aruco_dictionary);
  auto params = cv::aruco::DetectorParameters::create();
  if (subpixel) params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  PoseFromCorners pose(scene.intrinsics, scene.marker_mm);
  int id = scene.marker_id;
  return [=](const cv::Mat& image) -> std::optional<double> {
    std::vector<Corners> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(image, dict, corners, ids, params);
    for (size_t k = 0; k < ids.size(); ++k) {
      if (ids[k] == id) return pose.Z(corners[k]);
    }
    return std::nullopt;
  };
}

// libapriltag with its own defaults (quad_decimate 2, refine_edges, 2 bits corrected).
Peer LibAprilTag(const rig::RigScene& scene, const std::string& family) {
  vision::AprilTagSettings defaults;
  defaults.quad_decimate = 2;
  std::shared_ptr<vision::AprilTagFinder> finder =
      vision::AprilTagFinder::Make(family, defaults).value();
  PoseFromCorners pose(scene.intrinsics, scene.marker_mm);
  int id = scene.marker_id;
  return [=](const cv::Mat& image) -> std::optional<double> {
    for (const vision::TagCorners& tag : finder->Find(image)) {
      if (tag.id == id) return pose.Z(tag.corners);
    }
    return std::nullopt;
  };
}

struct Score {
  double found_ratio = 0, z_mae_mm = 0, ms_per_frame = 0;
};

Score Measure(const Peer& peer, const std::vector<Frame>& frames, int reps) {
  Score s;
  int found = 0;
  double abs_z = 0;
  std::vector<double> times;
  for (int r = 0; r < reps; ++r) {
    for (const Frame& f : frames) {
      auto t0 = std::chrono::steady_clock::now();
      std::optional<double> z = peer(f.image);
      times.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
              .count());
      if (r == 0 && z) {
        ++found;
        abs_z += std::abs(*z - f.true_z);
      }
    }
  }
  s.ms_per_frame = Median(times);
  s.found_ratio = static_cast<double>(found) / frames.size();
  s.z_mae_mm = found ? abs_z / found : NAN;
  return s;
}

struct Family {
  std::string label;  // "aruco" or "apriltag"
  std::string dictionary;
  std::vector<std::pair<std::string, std::function<Peer(const rig::RigScene&)>>> peers;
};

std::vector<Family> Families() {
  using cv::aruco::DICT_6X6_250;
  using cv::aruco::DICT_APRILTAG_36h11;
  return {
      {"aruco",
       "DICT_6X6_250",
       {{"aruco_bare", [](auto& s) { return Aruco(s, DICT_6X6_250, false); }},
        {"aruco_subpix", [](auto& s) { return Aruco(s, DICT_6X6_250, true); }},
        {"luxpose", [](auto& s) { return Ours(s); }}}},
      // OpenCV reads libapriltag's tags turned 180 degrees; z does not depend on it.
      {"apriltag",
       "apriltag:tag36h11",
       {{"aruco_bare", [](auto& s) { return Aruco(s, DICT_APRILTAG_36h11, false); }},
        {"aruco_subpix", [](auto& s) { return Aruco(s, DICT_APRILTAG_36h11, true); }},
        {"libapriltag", [](auto& s) { return LibAprilTag(s, "tag36h11"); }},
        {"luxpose", [](auto& s) { return Ours(s); }}}},
  };
}

template <typename F>
double TimeMs(F&& f) {
  auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
      .count();
}

// Video: a marker sweeping across a 1080p view and away, under the rig's light. Per
// frame, the stream's tracker next to a full search and to bare ArUco: median time, the
// frames where each found the marker, and how far the tracker's pose is from the full
// search's.
nlohmann::json MeasureTracking(int frames) {
  rig::RigScene scene;
  scene.intrinsics = {1000, 1000, 960, 540, {}, 1920, 1080};
  std::vector<cv::Mat> video;
  cv::RNG rng(31);
  for (int i = 0; i < frames; ++i) {
    rig::MarkerPlacement where{-200 + 400.0 * i / frames, 40 * std::sin(i * 0.1),
                               450 + 300.0 * i / frames};
    video.push_back(rig::RenderFrame(scene, where, rig::Light{120}, rng));
  }
  VisionConfig config;
  config.intrinsics = scene.intrinsics;
  config.marker.side_mm = scene.marker_mm;
  config.marker.ids = {0};
  auto detector = *vision::MarkerDetector::Make(config);
  Peer bare = Aruco(scene, cv::aruco::DICT_6X6_250, false);
  vision::MarkerTracker tracker;
  std::vector<double> t_track, t_full, t_bare;
  int found_track = 0, found_full = 0, found_bare = 0;
  double worst = 0;
  for (const cv::Mat& frame : video) {
    Result<vision::Detection> tracked = InvalidArgument(""), full = InvalidArgument("");
    t_track.push_back(TimeMs([&] { tracked = tracker.Detect("cam", *detector, frame); }));
    t_full.push_back(TimeMs([&] { full = detector->Detect(frame); }));
    std::optional<double> z;
    t_bare.push_back(TimeMs([&] { z = bare(frame); }));
    const vision::MarkerPose* a = tracked->FirstTracked();
    const vision::MarkerPose* b = full->FirstTracked();
    found_track += a != nullptr;
    found_full += b != nullptr;
    found_bare += z.has_value();
    if (a && b) {
      // A pose the stream's flip gate switched is the full search's other solution.
      vision::MarkerPose same = *b;
      if (a->flip_corrected) same.SwapSolutions();
      for (double d : {a->x_mm - same.x_mm, a->y_mm - same.y_mm, a->z_mm - same.z_mm})
        worst = std::max(worst, std::abs(d));
    }
  }
  double track = Median(t_track), full = Median(t_full), b = Median(t_bare);
  std::printf(
      "\nvideo, 1920x1080, %d frames of a moving marker: tracker %.2f ms/frame median "
      "(%d "
      "full searches), full search %.2f ms, bare ArUco %.2f ms: x%.2f of full, x%.2f of "
      "bare; found %d / %d / %d; poses within %.4f mm of the full search's same "
      "solution (%d flips corrected)\n",
      frames, track, tracker.full_searches(), full, b, track / full, track / b,
      found_track, found_full, found_bare, worst, tracker.flips_corrected());
  return {{"row", "video 1080p"},
          {"tracker_ms", track},
          {"full_search_ms", full},
          {"aruco_bare_ms", b},
          {"frames", frames},
          {"full_searches", tracker.full_searches()},
          {"found_tracker", found_track},
          {"found_full", found_full},
          {"found_bare", found_bare},
          {"max_pose_difference_mm", worst},
          {"flips_corrected", tracker.flips_corrected()}};
}

// How many of the eight markers 1..8 a detector reads in a frame.
using IdCounter = std::function<int(const cv::Mat&)>;

int CountOneToEight(const std::vector<int>& ids) {
  return static_cast<int>(
      std::count_if(ids.begin(), ids.end(), [](int id) { return id >= 1 && id <= 8; }));
}

IdCounter OursCounting(const rig::RigScene& scene) {
  VisionConfig config;
  config.intrinsics = scene.intrinsics;
  config.marker.dictionary = scene.dictionary;
  config.marker.side_mm = scene.marker_mm;
  auto detector = *vision::MarkerDetector::Make(config);
  return [detector](const cv::Mat& image) {
    std::vector<int> ids;
    if (auto d = detector->Detect(image); d.ok()) {
      for (const auto& m : d->markers) ids.push_back(m.id);
    }
    return CountOneToEight(ids);
  };
}

IdCounter ArucoCounting(int aruco_dictionary) {
  auto dict = cv::aruco::getPredefinedDictionary(aruco_dictionary);
  return [dict](const cv::Mat& image) {
    std::vector<Corners> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(image, dict, corners, ids);
    return CountOneToEight(ids);
  };
}

IdCounter LibAprilTagCounting() {
  vision::AprilTagSettings defaults;
  defaults.quad_decimate = 2;
  std::shared_ptr<vision::AprilTagFinder> finder =
      vision::AprilTagFinder::Make("tag36h11", defaults).value();
  return [finder](const cv::Mat& image) {
    std::vector<int> ids;
    for (const vision::TagCorners& tag : finder->Find(image)) ids.push_back(tag.id);
    return CountOneToEight(ids);
  };
}

// Recall by size: eight markers of 16 to 32 px in one ideal 1920x1080 frame (f = 1000
// px, a two-cell quiet zone), ArUco and tag36h11, each detector's count of the eight.
nlohmann::json MeasureRecallBySize() {
  nlohmann::json rows = nlohmann::json::array();
  std::printf("\nrecall by size, 8 markers per 1920x1080 frame: found of 8\n");
  std::printf("%-19s %-13s %4s %4s %4s %4s %4s\n", "dictionary", "detector", "16", "18",
              "20", "24", "32");
  rig::RigScene scene;
  scene.intrinsics = {1000, 1000, 960, 540, {}, 1920, 1080};
  scene.quiet_zone_cells = 2;
  using cv::aruco::DICT_6X6_250;
  using cv::aruco::DICT_APRILTAG_36h11;
  const std::vector<std::tuple<std::string, std::string, IdCounter>> detectors = {
      {"DICT_6X6_250", "luxpose", nullptr},
      {"DICT_6X6_250", "aruco_bare", ArucoCounting(DICT_6X6_250)},
      {"apriltag:tag36h11", "luxpose", nullptr},
      {"apriltag:tag36h11", "libapriltag", LibAprilTagCounting()},
      {"apriltag:tag36h11", "aruco_bare", ArucoCounting(DICT_APRILTAG_36h11)}};
  for (const auto& [dictionary, name, given] : detectors) {
    scene.dictionary = dictionary;
    IdCounter count = given ? given : OursCounting(scene);
    std::printf("%-19s %-13s", dictionary.c_str(), name.c_str());
    for (double side : {16.0, 18.0, 20.0, 24.0, 32.0}) {
      const int found = count(rig::EightMarkersOfSide(scene, side));
      std::printf(" %4d", found);
      rows.push_back({{"row", "recall by size"},
                      {"dictionary", dictionary},
                      {"detector", name},
                      {"side_px", side},
                      {"found_of_8", found}});
    }
    std::printf("\n");
  }
  return rows;
}

// Tilt: rig::TiltedFrames at 0 to 70 degrees, luxpose (any id) against bare ArUco with
// and without subpixel refinement: found, and z MAE on the frames all three found.
nlohmann::json MeasureTilt(int step_deg) {
  nlohmann::json rows = nlohmann::json::array();
  std::printf(
      "\ntilt, 60 ideal 1920x1080 frames an angle: found; z MAE mm where all "
      "found\n%5s  %-26s %-26s\n",
      "angle", "luxpose / bare / subpix", "z MAE luxpose / bare / subpix");
  const rig::RigScene scene = rig::TiltScene();
  VisionConfig config;
  config.intrinsics = scene.intrinsics;
  config.marker.side_mm = scene.marker_mm;
  auto detector = *vision::MarkerDetector::Make(config);
  for (int angle = 0; angle <= 70; angle += step_deg) {
    int found[3] = {0, 0, 0}, all = 0;
    double abs_z[3] = {0, 0, 0};
    for (const rig::TiltedFrame& f : rig::TiltedFrames(angle)) {
      rig::RigScene of = scene;
      of.marker_id = f.id;
      std::optional<double> z[3];
      if (auto d = detector->Detect(f.image); d.ok()) {
        for (const auto& m : d->markers) z[0] = m.id == f.id ? m.z_mm : z[0];
      }
      z[1] = Aruco(of, cv::aruco::DICT_6X6_250, false)(f.image);
      z[2] = Aruco(of, cv::aruco::DICT_6X6_250, true)(f.image);
      for (int k = 0; k < 3; ++k) found[k] += z[k].has_value();
      if (!z[0] || !z[1] || !z[2]) continue;
      ++all;
      for (int k = 0; k < 3; ++k) abs_z[k] += std::abs(*z[k] - f.true_z_mm);
    }
    auto mae = [&](int k) { return all ? abs_z[k] / all : NAN; };
    std::printf("%4d°  %2d / %2d / %2d of 60         %6.2f / %6.2f / %6.2f (%d frames)\n",
                angle, found[0], found[1], found[2], mae(0), mae(1), mae(2), all);
    rows.push_back({{"row", "tilt"},
                    {"angle_deg", angle},
                    {"found_luxpose", found[0]},
                    {"found_aruco_bare", found[1]},
                    {"found_aruco_subpix", found[2]},
                    {"z_mae_luxpose_mm", mae(0)},
                    {"z_mae_aruco_bare_mm", mae(1)},
                    {"z_mae_aruco_subpix_mm", mae(2)}});
  }
  return rows;
}

// Any id allowed: a camera that lists no ids searches the whole frame at full resolution
// (a marker too small for the half-resolution pass must not be lost), against a camera
// listing the marker's id (half resolution first) and bare ArUco, each with OpenCV on
// two threads as a service would run it. Rail frames at 1080p and 2160p (f scaled with
// the width); median ms per frame and ratios to bare ArUco.
nlohmann::json MeasureAnyId(int stops, int reps) {
  nlohmann::json rows = nlohmann::json::array();
  cv::setNumThreads(2);
  std::printf("\nany id, OpenCV on 2 threads: median ms per frame (x bare ArUco)\n");
  for (auto [w, h] : {std::pair{1920, 1080}, {3840, 2160}}) {
    rig::RigScene scene;
    const double f = 1000.0 * w / 1920;
    scene.intrinsics = {f, f, w / 2.0, h / 2.0, {}, w, h};
    std::vector<Frame> frames = RailFrames(scene, stops, 150);
    rig::RigScene any = scene;
    auto any_peer = [&] {
      VisionConfig config;
      config.intrinsics = any.intrinsics;
      config.marker.side_mm = any.marker_mm;
      auto detector = *vision::MarkerDetector::Make(config);
      return Peer([detector](const cv::Mat& image) -> std::optional<double> {
        auto d = detector->Detect(image);
        if (!d.ok() || d->markers.empty()) return std::nullopt;
        return d->markers[0].z_mm;
      });
    }();
    Score bare = Measure(Aruco(scene, cv::aruco::DICT_6X6_250, false), frames, reps);
    Score listed = Measure(Ours(scene), frames, reps);
    Score anyid = Measure(any_peer, frames, reps);
    std::printf(
        "%5dx%-5d bare ArUco %7.2f   luxpose any id %7.2f (x%.2f)   listed id "
        "%7.2f (x%.2f)   found %.0f%% / %.0f%% / %.0f%%\n",
        w, h, bare.ms_per_frame, anyid.ms_per_frame,
        anyid.ms_per_frame / bare.ms_per_frame, listed.ms_per_frame,
        listed.ms_per_frame / bare.ms_per_frame, 100 * bare.found_ratio,
        100 * anyid.found_ratio, 100 * listed.found_ratio);
    rows.push_back(
        {{"row", "any id"},
         {"width", w},
         {"aruco_bare_ms", bare.ms_per_frame},
         {"any_id_ms", anyid.ms_per_frame},
         {"listed_id_ms", listed.ms_per_frame},
         {"any_id_vs_aruco_bare", anyid.ms_per_frame / bare.ms_per_frame},
         {"listed_id_vs_aruco_bare", listed.ms_per_frame / bare.ms_per_frame}});
  }
  cv::setNumThreads(1);
  return rows;
}

// Resident bytes of this process now (Linux /proc/self/statm).
double ResidentMb() {
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1e6;
}

// What `cameras` tag36h11 cameras cost in resident memory, luxpose's against bare
// libapriltag's one detector and family per camera.
nlohmann::json MeasureAprilTagMemory(int cameras) {
  VisionConfig config;
  config.intrinsics = {1000, 1000, 960, 540, {}, 1920, 1080};
  config.marker.dictionary = "apriltag:tag36h11";
  config.marker.side_mm = 40;
  const double before = ResidentMb();
  std::vector<std::shared_ptr<const vision::MarkerDetector>> ours;
  for (int i = 0; i < cameras; ++i) {
    config.intrinsics.fx = 1000 + i;  // each camera its own
    auto detector = vision::MarkerDetector::Make(config);
    if (!detector.ok()) {
      std::fprintf(stderr, "%s\n", detector.status().ToString().c_str());
      return {};
    }
    ours.push_back(*detector);
  }
  const double ours_mb = (ResidentMb() - before) / cameras;
  ours.clear();
  const double between = ResidentMb();
  std::vector<std::pair<vision::AprilTagFamilyPtr, apriltag_detector_t*>> bare;
  for (int i = 0; i < cameras; ++i) {
    bare.emplace_back(vision::CreateAprilTagFamily("tag36h11"),
                      apriltag_detector_create());
    apriltag_detector_add_family_bits(bare.back().second, bare.back().first.get(), 2);
  }
  const double bare_mb = (ResidentMb() - between) / cameras;
  for (auto& [family, detector] : bare) apriltag_detector_destroy(detector);
  std::printf(
      "\nmemory, %d tag36h11 cameras: luxpose %.2f MB per camera (one decode table per "
      "family, shared), bare libapriltag %.2f MB per camera: x%.3f\n",
      cameras, ours_mb, bare_mb, ours_mb / bare_mb);
  return {{"row", "memory tag36h11"},
          {"cameras", cameras},
          {"luxpose_mb_per_camera", ours_mb},
          {"apriltag_bare_mb_per_camera", bare_mb},
          {"ratio", ours_mb / bare_mb}};
}

void PrintRow(const std::string& family, int width, const std::string& row,
              const std::string& peer, const Score& s, const Score& base) {
  std::printf("%-9s %5d  %-12s %-13s %6.1f%%  %8.2f  %7.2f   x%.2f  x%.2f\n",
              family.c_str(), width, row.c_str(), peer.c_str(), 100 * s.found_ratio,
              s.z_mae_mm, s.ms_per_frame, s.z_mae_mm / base.z_mae_mm,
              s.ms_per_frame / base.ms_per_frame);
}

}  // namespace
}  // namespace luxpose

int main(int argc, char** argv) {
  using namespace luxpose;
  CLI::App app{"luxpose detectors against their peers on rig frames"};
  int stops = 22, reps = 3;
  std::string out, only;
  int video_frames = 120, memory_cameras = 100, tilt_step = 10;
  app.add_option("--only", only,
                 "one part: aruco, apriltag, size, tilt, anyid, video or memory");
  app.add_option("--memory-cameras", memory_cameras,
                 "tag36h11 cameras for the memory row")
      ->check(CLI::Range(1, 1000));
  app.add_option("--tilt-step", tilt_step, "degrees between the tilt rows, from 0 to 70")
      ->check(CLI::Range(1, 70));
  app.add_option("--video-frames", video_frames, "frames of the tracking video")
      ->check(CLI::Range(2, 10000));
  app.add_option("--stops", stops, "rail stops per run, 220..1060 mm")
      ->check(CLI::Range(2, 1000));
  app.add_option("--reps", reps, "timed passes over each row's frames")
      ->check(CLI::Range(1, 100));
  app.add_option("--out", out, "write the figures as a JSON list");
  CLI11_PARSE(app, argc, argv);

  cv::setNumThreads(1);
  nlohmann::json results = nlohmann::json::array();
  // First: the resident size only grows by what a fresh process allocates.
  if (only.empty() || only == "memory")
    results.push_back(MeasureAprilTagMemory(memory_cameras));
  std::printf("%-9s %5s  %-12s %-13s %7s  %8s  %7s  %6s %6s\n", "family", "width", "row",
              "detector", "found", "z MAE mm", "ms/frame", "z/bare", "t/bare");
  for (const Family& family : Families()) {
    if (!only.empty() && family.label != only) continue;
    for (auto [w, h] : {std::pair{1280, 720}, {1920, 1080}}) {
      rig::RigScene scene;
      scene.intrinsics = {1000, 1000, w / 2.0, h / 2.0, {}, w, h};
      scene.dictionary = family.dictionary;
      std::vector<Frame> ideal = RailFrames(scene, stops, -1);
      std::vector<std::pair<std::string, std::vector<Frame>>> rows;
      cv::RNG rng(23);
      for (const Degradation& d : Degradations()) {
        std::vector<Frame> frames = ideal;
        for (Frame& f : frames) f.image = d.apply(f.image, rng);
        rows.emplace_back(d.name, std::move(frames));
      }
      rows.emplace_back("rig 40 lux", RailFrames(scene, stops, 40));
      rows.emplace_back("rig 250 lux", RailFrames(scene, stops, 250));
      for (const auto& [row, frames] : rows) {
        Score base;
        for (const auto& [name, make] : family.peers) {
          Score s = Measure(make(scene), frames, reps);
          if (name == "aruco_bare") base = s;
          PrintRow(family.label, w, row, name, s, base);
          results.push_back({{"family", family.label},
                             {"dictionary", family.dictionary},
                             {"width", w},
                             {"row", row},
                             {"detector", name},
                             {"found_ratio", s.found_ratio},
                             {"z_mae_mm", std::isfinite(s.z_mae_mm) ? s.z_mae_mm : -1},
                             {"ms_per_frame", s.ms_per_frame},
                             {"time_vs_aruco_bare", s.ms_per_frame / base.ms_per_frame}});
        }
      }
      std::fflush(stdout);
    }
  }
  if (only.empty() || only == "size") {
    for (auto& row : MeasureRecallBySize()) results.push_back(row);
  }
  if (only.empty() || only == "tilt") {
    for (auto& row : MeasureTilt(tilt_step)) results.push_back(row);
  }
  if (only.empty() || only == "anyid") {
    for (auto& row : MeasureAnyId(stops, reps)) results.push_back(row);
  }
  if (only.empty() || only == "video") results.push_back(MeasureTracking(video_frames));
  if (!out.empty()) std::ofstream(out) << results.dump(1) << "\n";
  return 0;
}
