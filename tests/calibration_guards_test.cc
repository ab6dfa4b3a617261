// The guards of calibration day through a real server: a camera registered with the
// wrong marker side or focal length is named on upload and on train (UploadRunResponse
// and ModelVersion `warnings`), a right one is not, and poses from another tracker are
// never checked; train --activate-if-better activates only what is no worse.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/cli_fixture.h"
#include "tests/test_support.h"
#include "vision/intrinsics_yaml.h"

namespace luxpose {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::DataPath;

class CalibrationGuardsTest : public testing::CliFixture {
 protected:
  // A rig run of 40 mm markers at x `x_mm`, z 300..700 mm: its folder.
  std::string RailRun(const std::string& name, const std::string& x_mm = "60",
                      const std::vector<std::string>& extra = {}) {
    const std::string dir = (dir_.path() / name).string();
    std::string cmd = std::string(LUXPOSE_RIG_BIN) + " --out '" + dir +
                      "' --z-from 300 --z-to 700 --z-step 50 --x-mm " + x_mm +
                      " --marker-mm 40 --frames-per-stop 1";
    for (const std::string& e : extra) cmd += " '" + e + "'";
    EXPECT_EQ(std::system((cmd + " > /dev/null").c_str()), 0) << cmd;
    return dir;
  }
  // The camera registered with `intrinsics` and a `marker_mm` marker; its run uploaded.
  json Upload(const std::string& camera, const std::string& intrinsics,
              const std::string& marker_mm, const std::string& frames) {
    CtlJson(
        {"camera", "add", camera, "--intrinsics", intrinsics, "--marker-mm", marker_mm});
    return CtlJson({"upload", camera, "--frames", frames});
  }
};

TEST_F(CalibrationGuardsTest, AWrongMarkerSideIsNamedOnUploadAndTrain) {
  const std::string run = RailRun("rail");
  const std::string yml = run + "/intrinsics.yml";
  json right = Upload("right", yml, "40", run);
  ASSERT_TRUE(right.contains("warnings")) << right.dump();
  EXPECT_TRUE(right["warnings"].empty()) << right["warnings"].dump();

  json wrong = Upload("wrong", yml, "50", run);
  ASSERT_EQ(wrong["warnings"].size(), 1u) << wrong.dump();
  const std::string w = wrong["warnings"][0];
  EXPECT_NE(w.find("measured depth is 1.2"), std::string::npos) << w;
  EXPECT_NE(w.find("is the marker 40 mm, not 50?"), std::string::npos) << w;
  EXPECT_NE(w.find("--marker-mm"), std::string::npos) << w;

  json trained = CtlJson({"train", "wrong", "--single-range"});
  ASSERT_EQ(trained["warnings"].size(), 1u) << trained.dump();
  EXPECT_NE(trained["warnings"][0].get<std::string>().find("40 mm, not 50"),
            std::string::npos);
  EXPECT_TRUE(CtlJson({"train", "right", "--single-range"})["warnings"].empty());

  auto text = Ctl({"upload", "wrong", "--frames", run});
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("\nwarning: measured depth is"), std::string::npos) << text.out;
  auto shown = Ctl({"models", "show", "wrong", "1"});
  EXPECT_NE(shown.out.find("warning: measured depth"), std::string::npos) << shown.out;
}

TEST_F(CalibrationGuardsTest, AWrongFocalLengthIsNamedAndLateralPositionTellsItApart) {
  const std::string run = RailRun("rail");
  auto intrinsics = vision::ReadIntrinsicsYaml(run + "/intrinsics.yml");
  ASSERT_TRUE(intrinsics.ok()) << intrinsics.status().ToString();
  Intrinsics shorter = *intrinsics;
  shorter.fx *= 0.9;
  shorter.fy *= 0.9;
  const std::string yml = (dir_.path() / "short.yml").string();
  std::ofstream(yml) << vision::IntrinsicsToYaml(shorter);
  json r = Upload("short", yml, "40", run);
  ASSERT_EQ(r["warnings"].size(), 1u) << r.dump();
  const std::string w = r["warnings"][0];
  EXPECT_NE(w.find("measured depth is 0.9"), std::string::npos) << w;
  EXPECT_NE(w.find("while lateral position is right"), std::string::npos) << w;
  EXPECT_NE(w.find("is the focal length"), std::string::npos) << w;
  EXPECT_EQ(w.find("marker-mm"), std::string::npos) << w;
}

TEST_F(CalibrationGuardsTest, PosesFromAnotherTrackerAreNeverChecked) {
  CtlJson({"camera", "add", "csv"});
  json r = CtlJson({"upload", "csv", DataPath("acteck_cw760.csv")});
  EXPECT_TRUE(r["warnings"].empty()) << r.dump();  // raw z is off by tens of percent
  EXPECT_TRUE(CtlJson({"train", "csv"})["warnings"].empty());
}

// Production trained on the whole run; a version trained on its near half alone would
// refuse production's far stops, so it is not activated, and says why. The same
// training again is no worse and answers all production does: activated.
TEST_F(CalibrationGuardsTest, ActivateIfBetterKeepsProductionWhereTheNewOneRefuses) {
  CtlJson({"camera", "add", "cam"});
  CtlJson({"upload", "cam", DataPath("acteck_cw760.csv")});
  std::ifstream in(DataPath("acteck_cw760.csv"));
  const std::string near = (dir_.path() / "near.csv").string();
  std::ofstream out(near);
  std::string line;
  std::getline(in, line);
  out << line << "\n";
  while (std::getline(in, line)) {
    const size_t second = line.find(',', line.find(',') + 1);
    if (std::stod(line.substr(second + 1)) < 600) out << line << "\n";  // true z
  }
  out.close();
  json v1 = CtlJson({"train", "cam", "--runs", "1"});
  EXPECT_TRUE(v1["activated"].get<bool>());
  CtlJson({"upload", "cam", near});

  json half = CtlJson({"train", "cam", "--runs", "2", "--activate-if-better"});
  EXPECT_FALSE(half["activated"].get<bool>()) << half.dump();
  EXPECT_EQ(half["aliases"]["production"], 1);
  const std::string refused = half["activation_reason"];
  EXPECT_NE(refused.find("it refuses what production (version 1) answers"),
            std::string::npos)
      << refused;

  json same = CtlJson({"train", "cam", "--runs", "1", "--activate-if-better"});
  ASSERT_TRUE(same.contains("activation_reason")) << same.dump();
  const std::string why = same["activation_reason"];
  EXPECT_NE(why.find("nested MAE"), std::string::npos) << why;
  // The same training on the same samples: no worse, and it answers all v1 does.
  EXPECT_TRUE(same["activated"].get<bool>()) << why;
  EXPECT_EQ(same["aliases"]["production"], same["version"]);

  auto both = Ctl({"train", "cam", "--activate", "--activate-if-better"});
  EXPECT_NE(both.exit_code, 0);
}

// The loop the plan prints: rig --plan, upload --frames runs/*, train
// --activate-if-better; then plan says the workspace is covered.
TEST_F(CalibrationGuardsTest, APlanIsCoveredInThreeCommands) {
  const std::string rail = RailRun("rail", "0", {"--width", "640", "--height", "480"});
  CtlJson({"camera", "add", "cam", "--intrinsics", rail + "/intrinsics.yml",
           "--marker-mm", "40", "--single-range"});
  CtlJson({"upload", "cam", "--frames", rail});
  CtlJson({"train", "cam"});
  const std::vector<std::string> workspace = {"--x-mm",   "-60,60",  "--y-mm", "-40,40",
                                              "--z-mm",   "300,700", "--lux",  "40,300",
                                              "--z-step", "50"};
  std::vector<std::string> plan = {"plan", "cam"};
  plan.insert(plan.end(), workspace.begin(), workspace.end());
  const std::string plan_file = (dir_.path() / "plan.json").string();
  std::ofstream(plan_file) << CtlJson(plan).dump();
  EXPECT_NE(Ctl(plan).out.find("luxposectl train cam --activate-if-better"),
            std::string::npos);

  const std::string runs = (dir_.path() / "runs").string();
  const std::string rig = std::string(LUXPOSE_RIG_BIN) + " --plan '" + plan_file +
                          "' --out '" + runs + "' --intrinsics '" + rail +
                          "/intrinsics.yml' --frames-per-stop 1 --width 640 --height 480";
  ASSERT_EQ(std::system((rig + " > /dev/null").c_str()), 0);
  std::vector<std::string> upload = {"upload", "cam", "--frames"};
  for (const auto& run : fs::directory_iterator(runs)) upload.push_back(run.path());
  json stored = CtlJson(upload);
  EXPECT_EQ(stored["stored"], upload.size() - 3) << stored.dump();
  EXPECT_EQ(stored["failed"], 0);
  for (const json& run : stored["runs"]) EXPECT_TRUE(run["warnings"].empty());

  json trained = CtlJson({"train", "cam", "--activate-if-better"});
  EXPECT_TRUE(trained["activated"].get<bool>()) << trained["activation_reason"];
  EXPECT_EQ(trained["aliases"]["production"], 2);
  EXPECT_NE(Ctl(plan).out.find("the whole workspace is tested by version 2"),
            std::string::npos)
      << Ctl(plan).out;
}

}  // namespace
}  // namespace luxpose
