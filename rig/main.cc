// luxpose-rig: renders a simulated calibration run (the CNC rail) as images, with
// manifest.csv in luxposectl's --frames upload format and the intrinsics used.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "rig/board_views.h"
#include "rig/render.h"
#include "vision/dictionary.h"
#include "vision/intrinsics_yaml.h"

namespace {

// --board-views N: N views of a calibration board instead of a rail run.
int WriteBoardViews(const std::string& out_dir, const luxpose::Intrinsics& in,
                    luxpose::vision::BoardSpec board, const std::string& squares,
                    int count, bool ideal, uint64_t seed) {
  namespace fs = std::filesystem;
  using namespace luxpose;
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

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace luxpose;
  std::string out_dir, intrinsics_file;
  uint64_t seed = 1;
  double z_from = 220, z_to = 1060, z_step = 10, lux_from = 40, lux_to = 310;
  double x_mm = 0, y_mm = 0;
  int frames_per_stop = 1;
  bool ideal = false;
  rig::RigScene scene;

  CLI::App app{"luxpose-rig: render a simulated rail calibration run"};
  app.add_option("--out", out_dir, "output folder (created)")->required();
  app.add_option("--seed", seed, "random seed: same seed, same bytes")
      ->capture_default_str();
  app.add_option("--z-from", z_from, "first stop, mm")->capture_default_str();
  app.add_option("--z-to", z_to, "last stop, mm (inclusive)")->capture_default_str();
  app.add_option("--z-step", z_step, "rail step, mm")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--x-mm", x_mm, "rail x offset, mm")->capture_default_str();
  app.add_option("--y-mm", y_mm, "rail y offset, mm")->capture_default_str();
  app.add_option("--frames-per-stop", frames_per_stop)
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--lux-from", lux_from, "lowest lux drawn per stop")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--lux-to", lux_to, "highest lux drawn per stop")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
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
                 "OpenCV calibration YAML (default: f=1000 px)");
  app.add_option("--width", scene.intrinsics.width)
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--height", scene.intrinsics.height)
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--ideal", ideal, "no blur, noise or clipping: geometry only");
  int board_views = 0;
  vision::BoardSpec board;
  std::string squares = "7x5";
  app.add_option("--board-views", board_views,
                 "render this many views of a calibration board instead of a rail run")
      ->check(CLI::Range(1, 500));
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
    return WriteBoardViews(out_dir, scene.intrinsics, board, squares, board_views, ideal,
                           seed);
  }
  if (auto d = vision::FindDictionary(scene.dictionary); !d.ok()) {
    std::cerr << "error: " << d.status().ToString() << "\n";
    return 1;
  }
  if (lux_to < lux_from || z_to < z_from) {
    std::cerr << "error: --lux-to and --z-to must not be below --lux-from and --z-from\n";
    return 1;
  }

  fs::create_directories(out_dir);
  std::ofstream(fs::path(out_dir) / "intrinsics.yml")
      << vision::IntrinsicsToYaml(scene.intrinsics);
  std::ofstream manifest(fs::path(out_dir) / "manifest.csv");
  manifest << "file,true_x_mm,true_y_mm,true_z_mm,lux,stop\n";
  manifest << std::setprecision(10);

  cv::RNG rng(seed);
  int stop = 0, frames = 0;
  for (double z = z_from; z <= z_to + 1e-9; z += z_step, ++stop) {
    double lux = std::round(rng.uniform(lux_from, lux_to) * 10) / 10;
    for (int f = 0; f < frames_per_stop; ++f) {
      std::ostringstream name;
      name << "stop" << std::setw(4) << std::setfill('0') << stop << "_f" << std::setw(3)
           << f << ".png";
      // Several frames per stop start as the rail stops, while autofocus settles; a
      // single frame per stop is the settled one.
      rig::Light light{lux, ideal, frames_per_stop == 1 ? rig::Light::kSettled : f};
      cv::Mat img = rig::RenderFrame(scene, {x_mm, y_mm, z, true}, light, rng);
      cv::imwrite((fs::path(out_dir) / name.str()).string(), img);
      manifest << name.str() << "," << x_mm << "," << y_mm << "," << z << "," << lux
               << "," << stop << "\n";
      ++frames;
    }
  }
  std::cout << "luxpose-rig: " << stop << " stops, " << frames << " frames of "
            << scene.intrinsics.width << "x" << scene.intrinsics.height << " in "
            << out_dir << "\n";
  return 0;
}
