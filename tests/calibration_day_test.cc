// A camera's calibration day through luxposectl against a real server, as a newcomer
// lives it: what the CLI says when a run has an unreadable stop, when a measurement is
// out of range, after a second training, and what `camera get` shows; and what
// luxpose-rig writes for a plan and a video.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <set>
#include <sstream>

#include "common/text.h"
#include "tests/cli_fixture.h"
#include "tests/test_support.h"

namespace luxpose {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CommandResult;
using testing::DataPath;
using testing::RunCtl;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// luxpose-rig with `args`, its stdout and stderr (kept in `scratch`).
CommandResult RunRig(const fs::path& scratch, const std::vector<std::string>& args) {
  const fs::path out = scratch / "rig.out", err = scratch / "rig.err";
  std::string cmd = LUXPOSE_RIG_BIN;
  for (const std::string& a : args) cmd += " '" + a + "'";
  const int status =
      std::system((cmd + " >'" + out.string() + "' 2>'" + err.string() + "'").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out), Slurp(err)};
}

class CalibrationDayTest : public testing::CliFixture {
 protected:
  // A three-stop rig run whose second stop's frame shows no marker.
  std::string RunWithABlankStop() {
    const std::string dir = (dir_.path() / "rail").string();
    std::string cmd = std::string(LUXPOSE_RIG_BIN) + " --out '" + dir +
                      "' --z-from 300 --z-to 500 --z-step 100 > /dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    cv::Mat blank(720, 1280, CV_8UC1, cv::Scalar(128));
    EXPECT_TRUE(cv::imwrite(dir + "/stop0001_f000.png", blank));
    return dir;
  }

  CommandResult Rig(const std::vector<std::string>& args) {
    return RunRig(dir_.path(), args);
  }
};

// luxpose-rig alone, no server.
class RigTest : public ::testing::Test {
 protected:
  CommandResult Rig(const std::vector<std::string>& args) {
    return RunRig(dir_.path(), args);
  }

  testing::TempDir dir_;
};

// The rows of a rig folder's manifest.csv after its header, split at commas.
std::vector<std::vector<std::string>> ManifestRows(const fs::path& dir) {
  std::ifstream in(dir / "manifest.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "file,true_x_mm,true_y_mm,true_z_mm,lux,stop");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream cells_in(line);
    for (std::string cell; std::getline(cells_in, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// The mean absolute grey-level difference of two frames of one size.
double MeanDifference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  return cv::mean(diff)[0];
}

// --video: every frame of the run, in manifest.csv's order, in one MJPG AVI of the
// rendered size that OpenCV reads back; the folder is written as well.
TEST_F(RigTest, VideoHoldsEveryFrameInManifestOrder) {
  const fs::path dir = dir_.path() / "rail", video = dir_.path() / "rail.avi";
  CommandResult r = Rig({"--out", dir.string(), "--video", video.string(), "--z-from",
                         "300", "--z-to", "500", "--z-step", "100", "--frames-per-stop",
                         "2", "--width", "320", "--height", "240"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = ManifestRows(dir);
  ASSERT_EQ(rows.size(), 6u);
  cv::VideoCapture in(video.string());
  ASSERT_TRUE(in.isOpened());
  EXPECT_EQ(in.get(cv::CAP_PROP_FRAME_COUNT), 6);
  size_t n = 0;
  for (cv::Mat frame; in.read(frame); ++n) {
    ASSERT_LT(n, rows.size());
    ASSERT_EQ(frame.size(), cv::Size(320, 240));
    cv::cvtColor(frame, frame, cv::COLOR_BGR2GRAY);
    const cv::Mat png = cv::imread((dir / rows[n][0]).string(), cv::IMREAD_GRAYSCALE);
    // Within JPEG's error of its own PNG, and farther from the next frame's (the noise
    // differs frame to frame).
    const double own = MeanDifference(frame, png);
    EXPECT_LT(own, 2.5) << rows[n][0];
    const cv::Mat next =
        cv::imread((dir / rows[(n + 1) % rows.size()][0]).string(), cv::IMREAD_GRAYSCALE);
    EXPECT_LT(own, MeanDifference(frame, next)) << rows[n][0];
  }
  EXPECT_EQ(n, rows.size());

  CommandResult mp4 = Rig({"--out", dir.string(), "--video", "rail.mp4"});
  EXPECT_NE(mp4.exit_code, 0);
  EXPECT_NE(mp4.err.find("--video rail.mp4: give a .avi file (MJPG in AVI)"),
            std::string::npos)
      << mp4.err;
}

// --plan: every run of `luxposectl plan --json` in its own folder, run01, run02, ...,
// with the plan's x, y and z stops and light in each manifest, the intrinsics given, and
// a seed of its own. The text plan ends with the commands of the whole loop.
TEST_F(CalibrationDayTest, RigRendersEveryRunOfAPlanIntoItsOwnFolder) {
  CtlJson({"camera", "add", "rig"});
  const std::vector<std::string> workspace = {"plan",   "rig",    "--x-mm",   "-60,60",
                                              "--y-mm", "-40,40", "--z-mm",   "300,500",
                                              "--lux",  "50,200", "--z-step", "100"};
  CommandResult text = Ctl(workspace);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(
      text.out.find("  run01 at x -60, y -40 mm: z 300 to 500 mm by 100, light 47 to "
                    "203 lux   # a lateral corner"),
      std::string::npos)
      << text.out;
  const std::string loop =
      "  luxposectl plan rig --x-mm -60,60 --y-mm -40,40 --z-mm 300,500 --lux 50,200 "
      "--z-step 100 --json > plan.json\n"
      "  luxpose-rig --plan plan.json --out runs/ --intrinsics camera.yaml   (or: "
      "luxposectl capture rig --plan plan.json --out runs/ with a real camera)\n"
      "  luxposectl upload rig --frames runs/*\n"
      "  luxposectl train rig --activate-if-better\n";
  ASSERT_GE(text.out.size(), loop.size());
  EXPECT_EQ(text.out.substr(text.out.size() - loop.size()), loop) << text.out;

  const json plan = CtlJson(workspace);
  ASSERT_GE(plan["runs"].size(), 2u) << plan;
  const fs::path plan_file = dir_.path() / "plan.json";
  std::ofstream(plan_file) << plan.dump();
  const fs::path camera = dir_.path() / "camera", runs = dir_.path() / "runs";
  ASSERT_EQ(Rig({"--out", camera.string(), "--z-from", "300", "--z-to", "300", "--width",
                 "320", "--height", "240"})
                .exit_code,
            0);
  const fs::path intrinsics = camera / "intrinsics.yml";
  CommandResult r = Rig({"--plan", plan_file.string(), "--out", runs.string(),
                         "--intrinsics", intrinsics.string(), "--seed", "7"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("run01: 3 stops, 3 frames (seed 7001)"), std::string::npos)
      << r.out;

  size_t folders = 0, stops = 0;
  for (const auto& entry : fs::directory_iterator(runs)) folders += entry.is_directory();
  EXPECT_EQ(folders, plan["runs"].size());
  std::set<std::string> lights;
  for (size_t k = 0; k < plan["runs"].size(); ++k) {
    const json& run = plan["runs"][k];
    const fs::path dir = runs / ("run0" + std::to_string(k + 1));
    EXPECT_EQ(Slurp(dir / "intrinsics.yml"), Slurp(intrinsics)) << dir;
    const auto rows = ManifestRows(dir);
    ASSERT_EQ(rows.size(), 3u) << dir;
    std::string light;
    for (size_t i = 0; i < rows.size(); ++i) {
      ASSERT_EQ(rows[i].size(), 6u);
      EXPECT_EQ(std::stod(rows[i][1]), run["x_mm"].get<double>()) << dir;
      EXPECT_EQ(std::stod(rows[i][2]), run["y_mm"].get<double>()) << dir;
      EXPECT_EQ(std::stod(rows[i][3]),
                run["z_from_mm"].get<double>() + i * run["z_step_mm"].get<double>())
          << dir;
      EXPECT_GE(std::stod(rows[i][4]), run["lux_from"].get<double>() - 0.05) << dir;
      EXPECT_LE(std::stod(rows[i][4]), run["lux_to"].get<double>() + 0.05) << dir;
      EXPECT_EQ(rows[i][5], std::to_string(i));
      light += rows[i][4] + ",";
    }
    EXPECT_EQ(rows.back()[3], ShowNumber(run["z_to_mm"].get<double>())) << dir;
    EXPECT_EQ(cv::imread((dir / rows[0][0]).string()).size(), cv::Size(320, 240));
    lights.insert(light);
    stops += rows.size();
  }
  EXPECT_EQ(stops, plan["stops"].get<size_t>());
  EXPECT_EQ(lights.size(), plan["runs"].size()) << "each run draws its own light";

  // The same seed renders the same bytes; a folder with runs in it is refused (upload
  // would take stale runs along).
  const fs::path again = dir_.path() / "again";
  ASSERT_EQ(Rig({"--plan", plan_file.string(), "--out", again.string(), "--intrinsics",
                 intrinsics.string(), "--seed", "7"})
                .exit_code,
            0);
  EXPECT_EQ(Slurp(again / "run02" / "manifest.csv"),
            Slurp(runs / "run02" / "manifest.csv"));
  EXPECT_EQ(Slurp(again / "run02" / "stop0001_f000.png"),
            Slurp(runs / "run02" / "stop0001_f000.png"));
  CommandResult full = Rig({"--plan", plan_file.string(), "--out", runs.string()});
  EXPECT_NE(full.exit_code, 0);
  EXPECT_NE(full.err.find("is not empty; with --plan give a new or empty folder"),
            std::string::npos)
      << full.err;
}

// A plan file that is not what `luxposectl plan --json` prints is refused, saying what
// was wrong and what is accepted; rail flags do not mix with --plan.
TEST_F(RigTest, RefusesAMalformedPlanSayingWhatItTakes) {
  const std::string not_a_plan =
      "not a plan; expected the JSON document `luxposectl plan CAMERA ... --json` "
      "prints, with its \"runs\" array";
  const std::string run =
      R"("x_mm": 0, "y_mm": 0, "z_from_mm": 300, "z_to_mm": 400, "z_step_mm": 100, )";
  const std::pair<std::string, std::string> cases[] = {
      {"{\"runs\": [", ": " + not_a_plan},
      {"[1, 2]", ": " + not_a_plan},
      {"{\"runs\": []}",
       " has no runs (the camera's version was tested on the whole workspace): nothing "
       "to render"},
      {"{\"runs\": [{\"x_mm\": 0, \"y_mm\": \"40\"}]}",
       ": run 1: 'y_mm' is missing or not a number"},
      {"{\"runs\": [{" + run + "\"lux_from\": 50, \"lux_to\": 90}, {" + run +
           "\"lux_from\": 90, \"lux_to\": 50}]}",
       ": run 2 is no rail run; accepted: 0 < z_from_mm <= z_to_mm, z_step_mm > 0, 0 <= "
       "lux_from <= lux_to"}};
  const fs::path file = dir_.path() / "plan.json", out = dir_.path() / "runs";
  for (const auto& [text, says] : cases) {
    std::ofstream(file) << text;
    CommandResult r = Rig({"--plan", file.string(), "--out", out.string()});
    EXPECT_NE(r.exit_code, 0) << text;
    EXPECT_NE(r.err.find("--plan " + file.string() + says), std::string::npos)
        << text << "\n"
        << r.err;
    EXPECT_FALSE(fs::exists(out)) << text;
  }
  const std::string none = (dir_.path() / "none.json").string();
  CommandResult missing = Rig({"--plan", none, "--out", out.string()});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("--plan cannot read '" + none + "'"), std::string::npos)
      << missing.err;
  CommandResult mixed =
      Rig({"--plan", file.string(), "--out", out.string(), "--z-step", "10"});
  EXPECT_NE(mixed.exit_code, 0);
  EXPECT_NE(mixed.err.find("--z-step excludes --plan"), std::string::npos) << mixed.err;
}

// A frame run with a stop that shows no marker: refused naming the stop's file and the
// CLI's flag; with --skip-invalid stored, the stop's file named in text and JSON.
TEST_F(CalibrationDayTest, AnUnreadableStopIsNamedByItsFileAndTheFlag) {
  const std::string dir = RunWithABlankStop();
  CtlJson({"camera", "add", "rig", "--intrinsics", dir + "/intrinsics.yml", "--marker-mm",
           "40"});
  CommandResult refused = Ctl({"upload", "rig", "--frames", dir});
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.err.find("sample 2 (stop0001_f000.png) frames:"), std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("--skip-invalid"), std::string::npos) << refused.err;
  EXPECT_EQ(refused.err.find("skip_invalid"), std::string::npos) << refused.err;

  CommandResult stored = Ctl({"upload", "rig", "--frames", dir, "--skip-invalid"});
  EXPECT_EQ(stored.exit_code, 0) << stored.err;
  EXPECT_NE(stored.out.find("2 samples accepted, 1 rejected"), std::string::npos)
      << stored.out;
  EXPECT_NE(stored.out.find("sample 2 (stop0001_f000.png) frames:"), std::string::npos)
      << stored.out;
  json again = CtlJson({"upload", "rig", "--frames", dir, "--skip-invalid"});
  ASSERT_EQ(again["errors"].size(), 1u);
  EXPECT_EQ(again["errors"][0]["row"], 2);
  EXPECT_EQ(again["errors"][0]["files"], "stop0001_f000.png");
  EXPECT_EQ(again["errors"][0]["field"], "frames");
}

// Intrinsics for another image size refuse every stop: the reason is said once, with its
// count, and --skip-invalid (which would store nothing) is not suggested. A file that is
// no calibration says what was expected.
TEST_F(CalibrationDayTest, ARunWithNoValidStopSaysItsReasonOnce) {
  const std::string dir = RunWithABlankStop();
  std::ifstream in(dir + "/intrinsics.yml");
  std::string yml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (auto [from, to] :
       {std::pair<std::string, std::string>{"1280", "640"}, {"720", "480"}})
    yml.replace(yml.find(from), from.size(), to);
  const std::string other = (dir_.path() / "vga.yml").string();
  std::ofstream(other) << yml;
  CtlJson({"camera", "add", "vga", "--intrinsics", other, "--marker-mm", "40"});
  CommandResult refused = Ctl({"upload", "vga", "--frames", dir});
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.err.find("3 of 3 samples are invalid; sample 1"), std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("intrinsics are for 640x480"), std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("(3 samples)"), std::string::npos) << refused.err;
  EXPECT_EQ(refused.err.find("skip-invalid"), std::string::npos) << refused.err;

  const std::string not_yaml = (dir_.path() / "notes.txt").string();
  std::ofstream(not_yaml) << "fx = 900, maybe\n";
  CommandResult bad = Ctl({"camera", "add", "bad", "--intrinsics", not_yaml});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("not a camera calibration file; expected OpenCV's YAML or XML"),
            std::string::npos)
      << bad.err;
}

// A frame upload shows its progress on a terminal, and nothing of it elsewhere (a pipe,
// or --json).
TEST_F(CalibrationDayTest, AFrameUploadShowsProgressOnlyOnATerminal) {
  const std::string dir = RunWithABlankStop();
  CtlJson({"camera", "add", "rig", "--intrinsics", dir + "/intrinsics.yml", "--marker-mm",
           "40"});
  CommandResult piped = Ctl({"upload", "rig", "--frames", dir, "--skip-invalid"});
  EXPECT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.err, "");
  EXPECT_EQ(piped.out.find("sending stops"), std::string::npos) << piped.out;
  CommandResult shown = testing::RunCtlOnTerminal(
      server_->address(), {"upload", "rig", "--frames", dir, "--skip-invalid"});
  EXPECT_EQ(shown.exit_code, 0) << shown.out;
  EXPECT_NE(shown.out.find("sending stops: 1 of 3"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("sending stops: 3 of 3"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("2 samples accepted, 1 rejected"), std::string::npos)
      << shown.out;
  CommandResult json_shown = testing::RunCtlOnTerminal(
      server_->address(), {"upload", "rig", "--frames", dir, "--skip-invalid", "--json"});
  EXPECT_EQ(json_shown.out.find("sending stops"), std::string::npos) << json_shown.out;
}

// predict --frame prints what raw predict prints: the robot-frame position with
// extrinsics, and which of x and y passed through.
TEST_F(CalibrationDayTest, PredictFrameShowsTheRobotFrame) {
  const std::string dir = (dir_.path() / "rail").string();
  std::string cmd = std::string(LUXPOSE_RIG_BIN) + " --out '" + dir +
                    "' --z-from 300 --z-to 900 --z-step 30 --seed 3 > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  CtlJson({"camera", "add", "rig", "--intrinsics", dir + "/intrinsics.yml", "--marker-mm",
           "40", "--single-range"});
  CtlJson({"upload", "rig", "--frames", dir, "--skip-invalid"});
  CtlJson({"train", "rig"});
  const std::string matrix = (dir_.path() / "t.yml").string();
  std::ofstream(matrix) << "robot_T_camera:\n  - [1, 0, 0, 100]\n  - [0, 1, 0, 0]\n"
                           "  - [0, 0, 1, 0]\n  - [0, 0, 0, 1]\n";
  CtlJson({"camera", "extrinsics", "rig", "--matrix", matrix});
  CommandResult r = Ctl({"predict", "rig", "--frame", dir + "/stop0010_f000.png", "--lux",
                         "120", "--allow-extrapolation"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("marker 0: corrected z"), std::string::npos) << r.out;
  // x + 100 mm: the marker sits near the axis, x about 0.
  EXPECT_NE(r.out.find("  robot frame: x 99.9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" mm (extrinsics 1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("x and y passed through along the measured ray"),
            std::string::npos)
      << r.out;
}

// Out of range: the CLI names its own flag, not the request field.
TEST_F(CalibrationDayTest, OutOfRangeNamesTheCliFlag) {
  CtlJson({"camera", "add", "acteck"});
  CtlJson({"upload", "acteck", DataPath("acteck_cw760.csv")});
  CtlJson({"train", "acteck"});
  CommandResult r = Ctl({"predict", "acteck", "--x", "-10.7", "--y", "33.3", "--z",
                         "1200", "--lux", "185"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("OUT_OF_RANGE"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--allow-extrapolation"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("allow_extrapolation"), std::string::npos) << r.err;
}

// evaluate goes through every row: a row outside what the version was tested on is
// listed as refused with its reason and counted; with --allow-extrapolation answered and
// marked extrapolated.
TEST_F(CalibrationDayTest, EvaluateListsRefusedRowsAndGoesOn) {
  CtlJson({"camera", "add", "acteck"});
  CtlJson({"upload", "acteck", DataPath("acteck_cw760.csv")});
  CtlJson({"train", "acteck"});
  std::ifstream in(DataPath("acteck_cw760.csv"));
  std::string csv((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(
      csv.substr(0, csv.find('\n')),
      "true_x_mm,true_y_mm,true_z_mm,measured_x_mm,measured_y_mm,measured_z_mm,lux");
  const std::string path = (dir_.path() / "with_far.csv").string();
  std::ofstream(path) << csv << "0,0,1300,-10.7,33.3,1500,185\n";

  CommandResult text = Ctl({"evaluate", "acteck", path});
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("refused: OUT_OF_RANGE: measurement"), std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find(", 1 refused\n"), std::string::npos) << text.out;

  json j = CtlJson({"evaluate", "acteck", path});
  EXPECT_EQ(j["refused"], 1);
  EXPECT_EQ(j["extrapolated"], 0);
  const json& rows = j["predictions"];
  ASSERT_GE(rows.size(), 2u);
  EXPECT_EQ(j["answered"].get<size_t>(), rows.size() - 1);
  EXPECT_TRUE(rows[0]["refused"].is_null());
  EXPECT_NE(rows.back()["refused"].get<std::string>().find("OUT_OF_RANGE"),
            std::string::npos);
  EXPECT_EQ(rows.back()["true_z_mm"], 1300);

  json anyway = CtlJson({"evaluate", "acteck", path, "--allow-extrapolation"});
  EXPECT_EQ(anyway["refused"], 0);
  EXPECT_EQ(anyway["extrapolated"], 1);
  EXPECT_EQ(anyway["predictions"].back()["extrapolated"], true);
  CommandResult marked = Ctl({"evaluate", "acteck", path, "--allow-extrapolation"});
  EXPECT_NE(marked.out.find("  extrapolated\n"), std::string::npos) << marked.out;
  EXPECT_NE(marked.out.find(", 1 extrapolated\n"), std::string::npos) << marked.out;
}

// A second training does not move production: the CLI says where each alias points
// and how to serve the new version; --json carries `activated` and the aliases.
TEST_F(CalibrationDayTest, ASecondTrainingSaysProductionStaysOnTheFirst) {
  CtlJson({"camera", "add", "acteck"});
  CtlJson({"upload", "acteck", DataPath("acteck_cw760.csv")});
  json first = CtlJson({"train", "acteck"});
  EXPECT_EQ(first["activated"], true);
  EXPECT_EQ(first["aliases"]["production"], 1);
  CommandResult second = Ctl({"train", "acteck"});
  EXPECT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.out.find("production -> v1\n"), std::string::npos) << second.out;
  EXPECT_NE(second.out.find("v2 does not serve production; to serve it: luxposectl "
                            "models activate acteck 2"),
            std::string::npos)
      << second.out;
  json third = CtlJson({"train", "acteck", "--activate"});
  EXPECT_EQ(third["version"], 3);
  EXPECT_EQ(third["activated"], true);
  EXPECT_EQ(third["aliases"]["production"], 3);
}

// `camera get`: readable times, "none" before a model, the intrinsics and the marker.
TEST_F(CalibrationDayTest, CameraGetIsReadable) {
  const std::string dir = (dir_.path() / "rail").string();
  std::string cmd = std::string(LUXPOSE_RIG_BIN) + " --out '" + dir +
                    "' --z-from 300 --z-to 300 > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  CtlJson({"camera", "add", "rig", "--intrinsics", dir + "/intrinsics.yml", "--marker-mm",
           "40", "--marker-id", "0"});
  CommandResult r = Ctl({"camera", "get", "rig"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("serving version: none"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("intrinsics: 1280x720 px, fx 1000.00 fy 1000.00"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("marker: DICT_6X6_250, side 40.0 mm, tracks ids 0"),
            std::string::npos)
      << r.out;
  const size_t created = r.out.find("created: 20");
  ASSERT_NE(created, std::string::npos) << r.out;
  EXPECT_EQ(r.out[created + 9 + 10], 'T') << r.out;  // 2026-12-21T...Z
}

}  // namespace
}  // namespace luxpose
