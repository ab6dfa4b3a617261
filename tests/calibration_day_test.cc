// A camera's calibration day through luxposectl against a real server, as a newcomer
// lives it: what the CLI says when a run has an unreadable stop, when a measurement is
// out of range, after a second training, and what `camera get` shows.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/cli_fixture.h"
#include "tests/test_support.h"

namespace luxpose {
namespace {

using nlohmann::json;
using testing::CommandResult;
using testing::DataPath;
using testing::RunCtl;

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
};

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
