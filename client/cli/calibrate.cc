// calibrate-intrinsics: a camera's intrinsics from views of a printed board, written as
// the OpenCV YAML that `camera add --intrinsics` takes. Local: no server is called.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "client/cli/commands.h"
#include "client/text_output.h"
#include "vision/intrinsics_calibration.h"
#include "vision/intrinsics_yaml.h"

namespace luxpose::cli {
namespace {

namespace fs = std::filesystem;

struct CalibrateOptions {
  vision::BoardSpec board;
  std::string squares = "7x5";
  std::string frames_dir;
  std::string out;
  vision::LensModelChoice lens;
};

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" ||
         ext == ".tif" || ext == ".tiff";
}

// Every image in `dir`, by file name, as 8-bit gray.
Result<std::vector<vision::CalibrationView>> ReadViews(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return NotFound("--frames " + dir + " is not a folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && IsImageFile(entry.path()))
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    return InvalidArgument("--frames " + dir +
                           " holds no images; accepted: .png, .jpg, .bmp or .tif files");
  }
  std::vector<vision::CalibrationView> views;
  for (const fs::path& f : files) {
    cv::Mat gray = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) return InvalidArgument("cannot decode " + f.string());
    views.push_back({f.filename().string(), gray});
  }
  return views;
}

nlohmann::json FitJson(const vision::IntrinsicsFit& fit, const std::string& out) {
  const Intrinsics& in = fit.intrinsics;
  nlohmann::json views = nlohmann::json::array();
  for (const vision::ViewFit& v : fit.views) {
    views.push_back(
        {{"file", v.name},
         {"corners", v.corners},
         {"used", v.used},
         {"error_px", v.used ? nlohmann::json(v.error_px) : nlohmann::json()}});
  }
  nlohmann::json std_dev;  // null: the fisheye model's fit gives none
  if (fit.std_dev) {
    std_dev = {{"fx", fit.std_dev->fx},
               {"fy", fit.std_dev->fy},
               {"cx", fit.std_dev->cx},
               {"cy", fit.std_dev->cy},
               {"distortion", fit.std_dev->distortion}};
  }
  return {{"out", out},
          {"rms_px", fit.rms_px},
          {"views_used", fit.views_used},
          {"views", views},
          {"intrinsics",
           {{"fx", in.fx},
            {"fy", in.fy},
            {"cx", in.cx},
            {"cy", in.cy},
            {"distortion", in.distortion},
            {"distortion_model", DistortionModelName(in.model)},
            {"width", in.width},
            {"height", in.height}}},
          {"std_dev", std_dev},
          {"warnings", fit.warnings}};
}

// " (±0.123456)": a fitted value's standard deviation, six significant digits;
// " (held)" for a term held fixed; nothing when the fit gave none.
std::string PlusMinus(const vision::IntrinsicsFit& fit, double std_dev) {
  if (!fit.std_dev) return "";
  return std_dev > 0 ? fmt::format(" (±{:.6g})", std_dev) : " (held)";
}

// "distortion k1 k2 p1 p2 k3: ..." with the names of the model's terms: OpenCV's five
// (more when a later one is not 0), or the fisheye model's four; each value with its
// standard deviation when the fit gave them.
std::string DistortionLine(const vision::IntrinsicsFit& fit) {
  const Intrinsics& in = fit.intrinsics;
  const std::vector<double> sd =
      fit.std_dev ? fit.std_dev->distortion : std::vector<double>();
  static const char* kRadial[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5",
                                  "k6", "s1", "s2", "s3", "s4", "tx", "ty"};
  static const char* kFisheye[] = {"k1", "k2", "k3", "k4"};
  const bool fisheye = in.model == DistortionModel::kFisheye;
  size_t terms = fisheye ? 4 : 5;
  for (size_t i = terms; !fisheye && i < in.distortion.size() && i < 14; ++i) {
    if (in.distortion[i] != 0) terms = i + 1;
  }
  std::string names, values;
  for (size_t i = 0; i < terms; ++i) {
    names += std::string(" ") + (fisheye ? kFisheye[i] : kRadial[i]);
    values += fmt::format(" {:.5f}", in.Coefficient(i)) +
              PlusMinus(fit, i < sd.size() ? sd[i] : 0);
  }
  return std::string("distortion") + (fisheye ? " (fisheye)" : "") + names + ":" + values;
}

void PrintFit(const vision::IntrinsicsFit& fit, const std::string& out) {
  const Intrinsics& in = fit.intrinsics;
  Print("{:<28} {:>7} {:>10}\n", "view", "corners", "error px");
  for (const vision::ViewFit& v : fit.views) {
    if (v.used) {
      Print("{:<28} {:>7} {:>10.3f}\n", v.name, v.corners, v.error_px);
    } else {
      Print("{:<28} {:>7} {:>10}\n", v.name, v.corners, "not used");
    }
  }
  Print("\n{} of {} views used; RMS reprojection error {:.3f} px\n", fit.views_used,
        fit.views.size(), fit.rms_px);
  const vision::IntrinsicsStdDev sd = fit.std_dev.value_or(vision::IntrinsicsStdDev{});
  Print("fx {:.2f}{}  fy {:.2f}{}  cx {:.2f}{}  cy {:.2f}{} px, {}x{}\n", in.fx,
        PlusMinus(fit, sd.fx), in.fy, PlusMinus(fit, sd.fy), in.cx, PlusMinus(fit, sd.cx),
        in.cy, PlusMinus(fit, sd.cy), in.width, in.height);
  Print("{}\n", DistortionLine(fit));
  for (const std::string& w : fit.warnings) Print("warning: {}\n", w);
  Print("wrote {} (camera add --intrinsics {})\n", out, out);
}

int Calibrate(const Globals& g, CalibrateOptions o) {
  if (Status s = vision::ParseSquares(o.squares, o.board); !s.ok()) return Fail(s);
  if (Status s = vision::CheckBoard(o.board); !s.ok()) return Fail(s);
  auto views = ReadViews(o.frames_dir);
  if (!views.ok()) return Fail(views.status());
  auto fit = vision::CalibrateIntrinsics(o.board, *views, o.lens);
  if (!fit.ok()) {
    return Fail(Status(fit.status().code(),
                       fit.status().message() + "; " + o.out + " not written"));
  }
  std::ofstream file(o.out, std::ios::binary | std::ios::trunc);
  file << vision::IntrinsicsToYaml(fit->intrinsics);
  if (!file.flush()) return Fail(InvalidArgument("cannot write " + o.out));
  return Emit(g, FitJson(*fit, o.out), [&] { PrintFit(*fit, o.out); });
}

}  // namespace

void AddCalibrateCommand(CLI::App& app, Globals& g) {
  auto o = std::make_shared<CalibrateOptions>();
  auto* cmd = app.add_subcommand(
      "calibrate-intrinsics",
      "a camera's intrinsics from board views (local; writes the YAML camera add takes)");
  cmd->add_option("--board", o->board.kind, "charuco or chessboard")
      ->capture_default_str();
  cmd->add_option("--squares", o->squares, "COLSxROWS squares (not inner corners)")
      ->capture_default_str();
  cmd->add_option("--square-mm", o->board.square_mm)->capture_default_str();
  cmd->add_option("--marker-mm", o->board.marker_mm, "ChArUco only")
      ->capture_default_str();
  cmd->add_option("--dictionary", o->board.dictionary, "ChArUco only")
      ->capture_default_str();
  cmd->add_option("--frames", o->frames_dir, "folder of board views (.png, .jpg)")
      ->required();
  cmd->add_option("--out", o->out, "intrinsics YAML to write")->required();
  cmd->add_flag("--fix-k3", o->lens.fix_k3,
                "hold k3 at 0 (a lens where it runs away: views short of the corners)");
  cmd->add_flag(
      "--rational", o->lens.rational,
      "fit the rational model's 8 terms (k1 k2 p1 p2 k3 k4 k5 k6; wide lenses)");
  cmd->add_flag("--fisheye", o->lens.fisheye,
                "fit the fisheye model's 4 terms (k1 k2 k3 k4 of cv::fisheye; lenses of "
                "about 120 degrees and more)");
  OnParsed(cmd, g, [&g, o](Client&) { return Calibrate(g, *o); });
}

}  // namespace luxpose::cli
