// The plan as JSON (formats/plan_json.h) and the manifest a capture appends to
// (formats/frame_manifest.h): what one writes, the other reads back exactly.
#include "formats/plan_json.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "formats/frame_manifest.h"
#include "testing/temp_dir.h"

namespace luxpose {
namespace {

namespace fs = std::filesystem;

// A fresh folder under the system's temporary one, removed at the end.
class Folder {
 public:
  std::string File(const std::string& name, const std::string& text = "") const {
    const std::string p = dir_.File(name);
    if (!text.empty()) std::ofstream(p) << text;
    return p;
  }
  std::string path() const { return dir_.path().string(); }

 private:
  luxpose::testing::TempDir dir_;
};

TEST(PlanJson, ReadsBackWhatPlanPrints) {
  PlannedRun run{-60, 40, 240, 1040, 20, 45.9, 306.1, "the corner"};
  nlohmann::json doc = {{"camera_id", "cam"}, {"runs", {PlannedRunJson(run)}}};
  Folder f;
  auto runs = ReadPlanRuns(f.File("plan.json", doc.dump(2)));
  ASSERT_TRUE(runs.ok()) << runs.status().ToString();
  ASSERT_EQ(runs->size(), 1u);
  EXPECT_EQ((*runs)[0].x_mm, -60);
  EXPECT_EQ((*runs)[0].lux_to, 306.1);
  EXPECT_EQ((*runs)[0].why, "the corner");
  EXPECT_EQ(StopDepths((*runs)[0]).size(), 41u);
}

TEST(PlanJson, NamesTheRunAndFieldThatIsWrong) {
  Folder f;
  auto missing = ReadPlanRuns(f.File("a.json", R"({"runs": [{"x_mm": 0}]})"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("run 1: 'y_mm' is missing or not a number"),
            std::string::npos)
      << missing.status().message();
  auto reversed = ReadPlanRuns(f.File(
      "b.json", R"({"runs": [{"x_mm": 0, "y_mm": 0, "z_from_mm": 500, "z_to_mm": 300,
                   "z_step_mm": 20, "lux_from": 40, "lux_to": 80}]})"));
  ASSERT_FALSE(reversed.ok());
  EXPECT_NE(reversed.status().message().find("run 1 is no rail run"), std::string::npos);
  auto other = ReadPlanRuns(f.File("c.json", R"([1, 2])"));
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.status().message().find("not a plan"), std::string::npos);
}

TEST(PlanJson, RunFoldersAreNumberedAsTheRigNumbersThem) {
  EXPECT_EQ(PlanRunFolder(1, 7), "run01");
  EXPECT_EQ(PlanRunFolder(12, 12), "run12");
  EXPECT_EQ(PlanRunFolder(3, 120), "run003");
}

TEST(PlanJson, StopDepthsReachTheLastStopDespiteRounding) {
  PlannedRun run{0, 0, 0.1, 0.7, 0.1, 0, 0, ""};
  auto depths = StopDepths(run);
  ASSERT_EQ(depths.size(), 7u);
  EXPECT_NEAR(depths.back(), 0.7, 1e-12);
}

TEST(FrameManifest, AppendedStopsReadBackExactly) {
  Folder f;
  Sample truth;
  truth.true_x_mm = 0.1 + 0.2;
  truth.true_z_mm = 340;
  truth.measured.lux = 123.456789012345;
  truth.stop = 3;
  FrameStop stop{truth, {f.File("stop0003_f000.png"), f.File("stop0003_f001.png")}, 0};
  ASSERT_TRUE(AppendToFrameManifest(f.path(), stop).ok());
  truth.stop = 4;
  truth.true_z_mm = 360;
  ASSERT_TRUE(
      AppendToFrameManifest(f.path(), {truth, {f.File("stop0004_f000.png")}, 0}).ok());
  auto stops = ReadFrameManifest(f.path());
  ASSERT_TRUE(stops.ok()) << stops.status().ToString();
  ASSERT_EQ(stops->size(), 2u);
  EXPECT_EQ((*stops)[0].truth.true_x_mm, 0.1 + 0.2);
  EXPECT_EQ((*stops)[0].truth.measured.lux, 123.456789012345);
  EXPECT_EQ((*stops)[0].frame_paths.size(), 2u);
  EXPECT_EQ((*stops)[1].truth.stop, 4);
  EXPECT_EQ((*stops)[1].truth.true_z_mm, 360);
}

}  // namespace
}  // namespace luxpose
