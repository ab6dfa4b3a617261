// luxpose-rig: renders a simulated calibration run (the CNC rail) as images, with
// manifest.csv in luxposectl's --frames upload format and the intrinsics used; or every
// run of a calibration plan (luxposectl plan --json), each into its own folder.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "formats/plan_json.h"
#include "rig/board_views.h"
#include "rig/render.h"
#include "vision/dictionary.h"
#include "vision/intrinsics_yaml.h"

namespace {

namespace fs = std::filesystem;
using namespace luxpose;

// --board-views N: N views of a calibration board instead of a rail run.
int WriteBoardViews(const std::string& out_dir, const Intrinsics& in,
                    vision::BoardSpec board, const std::string& squares, int count,
                    bool ideal, uint64_t seed) {
  Status s = vision::ParseSquares(squares, board);
  if (s.ok()) s = vision::CheckBoard(board);
  if (!s.ok()) {
    std::cerr << "error: " << s.ToString() << "\n";
    return 1;
  }
  fs::create_directories(out_dir);
  std::ofstream(fs::path(out_dir) / "intrinsics.yml") << vision::IntrinsicsToYaml(in);
  cv::RNG rng(seed);
  int i = 0;
  for (const rig::BoardPose& pose : rig::SpreadBoardPoses(in, board, count)) {
    std::ostringstream name;
    name << "view" << std::setw(3) << std::setfill('0') << i++ << ".png";
    cv::imwrite((fs::path(out_dir) / name.str()).string(),
                rig::RenderBoardView(in, board, pose, ideal, rng));
  }
  std::cout << "luxpose-rig: " << count << " views of a " << board.kind << " "
            << board.squares_x << "x" << board.squares_y << " board, " << in.width << "x"
            << in.height << ", in " << out_dir
            << " (true intrinsics in intrinsics.yml)\n";
  return 0;
}

// How every frame of a run is rendered.
struct FrameSettings {
  int frames_per_stop = 1;
  bool ideal = false;
  uint64_t seed = 1;
};

// With --plan, run k (from 1) renders with this seed: the runs differ, and each is
// reproducible by its own flags.
uint64_t RunSeed(uint64_t seed, size_t k) { return seed * 1000 + k; }

// Opens `video` on `path` for --video FILE: MJPG in AVI at 30 fps, through OpenCV's own
// MJPEG writer (no FFmpeg needed). That writer garbles gray frames in OpenCV 4.6, so
// frames go in as BGR.
Status OpenVideo(const std::string& path, cv::Size size, cv::VideoWriter& video) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".avi")
    return InvalidArgument("--video " + path + ": give a .avi file (MJPG in AVI)");
  video.open(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30,
             size, true);
  if (!video.isOpened())
    return InvalidArgument("--video " + path + ": cannot be written");
  return Status::Ok();
}

// Renders `run` into `out_dir` (created): a PNG per frame, manifest.csv listing them
// stop after stop, and intrinsics.yml; with a `video` path, every frame in the same
// order into it too. Returns the frames rendered.
Result<int> RenderRun(const rig::RigScene& scene, const PlannedRun& run,
                      const FrameSettings& settings, const std::string& out_dir,
                      const std::string& video_path) {
  const Intrinsics& in = scene.intrinsics;
  cv::VideoWriter video;
  if (!video_path.empty()) {
    LUXPOSE_RETURN_IF_ERROR(OpenVideo(video_path, cv::Size(in.width, in.height), video));
  }
  fs::create_directories(out_dir);
  std::ofstream(fs::path(out_dir) / "intrinsics.yml") << vision::IntrinsicsToYaml(in);
  std::ofstream manifest(fs::path(out_dir) / "manifest.csv");
  manifest << "file,true_x_mm,true_y_mm,true_z_mm,lux,stop\n";
  manifest << std::setprecision(10);

  cv::RNG rng(settings.seed);
  const std::vector<double> depths = StopDepths(run);
  const int per_stop = settings.frames_per_stop;
  for (size_t stop = 0; stop < depths.size(); ++stop) {
    const double z = depths[stop];
    const double lux = std::round(rng.uniform(run.lux_from, run.lux_to) * 10) / 10;
    for (int f = 0; f < per_stop; ++f) {
      std::ostringstream name;
      name << "stop" << std::setw(4) << std::setfill('0') << stop << "_f" << std::setw(3)
           << f << ".png";
      // Several frames per stop start as the rail stops, while autofocus settles; a
      // single frame per stop is the settled one.
      rig::Light light{lux, settings.ideal, per_stop == 1 ? rig::Light::kSettled : f};
      cv::Mat img = rig::RenderFrame(scene, {run.x_mm, run.y_mm, z, true}, light, rng);
      cv::imwrite((fs::path(out_dir) / name.str()).string(), img);
      if (video.isOpened()) {
        cv::Mat bgr;
        cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
        video.write(bgr);
      }
      manifest << name.str() << "," << run.x_mm << "," << run.y_mm << "," << z << ","
               << lux << "," << stop << "\n";
    }
  }
  return static_cast<int>(depths.size()) * per_stop;
}

// --plan PLAN.json: every run of the plan into its own folder under `out_dir`, run01,
// run02, ... in the plan's order.
int RenderPlan(const rig::RigScene& scene, const std::string& plan_file,
               const FrameSettings& settings, const std::string& out_dir) {
  auto runs = ReadPlanRuns(plan_file);
  if (!runs.ok()) {
    std::cerr << "error: " << runs.status().Prefixed("--plan ").ToString() << "\n";
    return 1;
  }
  if (runs->empty()) {
    std::cerr << "error: --plan " << plan_file
              << " has no runs (the camera's version was tested on the whole "
                 "workspace): nothing to render\n";
    return 1;
  }
  std::error_code ec;
  if (fs::exists(out_dir) && !fs::is_empty(out_dir, ec)) {
    std::cerr << "error: --out " << out_dir
              << " is not empty; with --plan give a new or empty folder (`luxposectl "
                 "upload CAMERA --frames "
              << (fs::path(out_dir) / "*").string() << "` uploads every folder in it)\n";
    return 1;
  }
  int frames = 0;
  for (size_t k = 1; k <= runs->size(); ++k) {
    const std::string name = PlanRunFolder(k, runs->size());
    const std::string dir = (fs::path(out_dir) / name).string();
    FrameSettings run_settings = settings;
    run_settings.seed = RunSeed(settings.seed, k);
    auto n = RenderRun(scene, (*runs)[k - 1], run_settings, dir, "");
    if (!n.ok()) {
      std::cerr << "error: " << n.status().ToString() << "\n";
      return 1;
    }
    frames += *n;
    std::cout << "luxpose-rig: " << name << ": " << StopDepths((*runs)[k - 1]).size()
              << " stops, " << *n << " frames (seed " << run_settings.seed << ") in "
              << dir << "\n";
  }
  std::cout << "luxpose-rig: " << runs->size() << " runs of " << plan_file << ", "
            << frames << " frames of " << scene.intrinsics.width << "x"
            << scene.intrinsics.height << " in " << out_dir << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir, intrinsics_file, video_file, plan_file;
  FrameSettings settings;
  PlannedRun run{0, 0, 220, 1060, 10, 40, 310, ""};
  rig::RigScene scene;

  CLI::App app{"luxpose-rig: render a simulated rail calibration run"};
  app.add_option("--out", out_dir, "output folder (created)")->required();
  app.add_option("--seed", settings.seed, "random seed: same seed, same bytes")
      ->capture_default_str();
  std::vector<CLI::Option*> rail = {
      app.add_option("--z-from", run.z_from_mm, "first stop, mm")->capture_default_str(),
      app.add_option("--z-to", run.z_to_mm, "last stop, mm (inclusive)")
          ->capture_default_str(),
      app.add_option("--z-step", run.z_step_mm, "rail step, mm")
          ->capture_default_str()
          ->check(CLI::PositiveNumber),
      app.add_option("--x-mm", run.x_mm, "rail x offset, mm")->capture_default_str(),
      app.add_option("--y-mm", run.y_mm, "rail y offset, mm")->capture_default_str(),
      app.add_option("--lux-from", run.lux_from, "lowest lux drawn per stop")
          ->capture_default_str()
          ->check(CLI::PositiveNumber),
      app.add_option("--lux-to", run.lux_to, "highest lux drawn per stop")
          ->capture_default_str()
          ->check(CLI::PositiveNumber)};
  app.add_option("--frames-per-stop", settings.frames_per_stop)
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--dictionary", scene.dictionary)->capture_default_str();
  app.add_option("--marker-id", scene.marker_id)
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--marker-mm", scene.marker_mm)
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--yaw-deg", scene.yaw_deg, "marker rotation about the vertical axis")
      ->capture_default_str();
  app.add_option("--intrinsics", intrinsics_file,
                 "OpenCV calibration YAML (default: f=1000 px); with --plan, for every "
                 "run");
  app.add_option("--width", scene.intrinsics.width)
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--height", scene.intrinsics.height)
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--ideal", settings.ideal, "no blur, noise or clipping: geometry only");
  auto* video =
      app.add_option(
             "--video", video_file,
             "also write every frame of the run into this .avi (MJPG, "
             "30 fps, the rendered size), in manifest.csv's order: "
             "stop after stop, the frames of a stop one after "
             "another; the folder is written as well; not with --plan or --board-views")
          ->option_text("FILE.avi");
  auto* plan = app.add_option("--plan", plan_file,
                              "render every run of PLAN.json (what `luxposectl plan "
                              "CAMERA ... --json` prints) instead of one from the rail "
                              "flags, each into its own folder under --out (new or "
                              "empty): run01, run02, ... in the plan's order; run k "
                              "with seed SEED*1000+k, --intrinsics and the other flags "
                              "for every run; for a video, render a run by its flags")
                   ->option_text("PLAN.json");
  for (CLI::Option* o : rail) plan->excludes(o);
  plan->excludes(video);
  int board_views = 0;
  vision::BoardSpec board;
  std::string squares = "7x5";
  auto* views =
      app.add_option(
             "--board-views", board_views,
             "render this many views of a calibration board instead of a rail run")
          ->check(CLI::Range(1, 500));
  views->excludes(video);
  views->excludes(plan);
  app.add_option("--board", board.kind, "with --board-views: charuco or chessboard")
      ->capture_default_str();
  app.add_option("--squares", squares, "with --board-views: COLSxROWS squares")
      ->capture_default_str();
  app.add_option("--square-mm", board.square_mm, "with --board-views")
      ->capture_default_str();
  app.add_option("--board-marker-mm", board.marker_mm, "with --board-views: ChArUco")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  if (!intrinsics_file.empty()) {
    auto in = vision::ReadIntrinsicsYaml(intrinsics_file);
    if (!in.ok()) {
      std::cerr << "error: " << in.status().ToString() << "\n";
      return 1;
    }
    scene.intrinsics = *in;
  } else {
    scene.intrinsics.cx = scene.intrinsics.width / 2.0;
    scene.intrinsics.cy = scene.intrinsics.height / 2.0;
  }
  if (board_views > 0) {
    board.dictionary = scene.dictionary;
    return WriteBoardViews(out_dir, scene.intrinsics, board, squares, board_views,
                           settings.ideal, settings.seed);
  }
  if (auto d = vision::FindDictionary(scene.dictionary); !d.ok()) {
    std::cerr << "error: " << d.status().ToString() << "\n";
    return 1;
  }
  if (!plan_file.empty()) return RenderPlan(scene, plan_file, settings, out_dir);
  if (run.lux_to < run.lux_from || run.z_to_mm < run.z_from_mm) {
    std::cerr << "error: --lux-to and --z-to must not be below --lux-from and --z-from\n";
    return 1;
  }
  auto frames = RenderRun(scene, run, settings, out_dir, video_file);
  if (!frames.ok()) {
    std::cerr << "error: " << frames.status().ToString() << "\n";
    return 1;
  }
  std::cout << "luxpose-rig: " << StopDepths(run).size() << " stops, " << *frames
            << " frames of " << scene.intrinsics.width << "x" << scene.intrinsics.height
            << " in " << out_dir << (video_file.empty() ? "" : " and " + video_file)
            << "\n";
  return 0;
}
