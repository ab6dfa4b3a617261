// luxposectl against a real server: --json documents, exit codes and error messages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/cli_fixture.h"
#include "tests/report_check.h"
#include "tests/test_support.h"

namespace luxpose {
namespace {

using nlohmann::json;
using testing::CommandResult;
using testing::DataPath;
using testing::RunCtl;

class CliTest : public testing::CliFixture {
 protected:
  void Calibrate() {
    CtlJson({"camera", "add", "acteck", "--cell", "cell-1", "--ranges", "165,200"});
    CtlJson({"upload", "acteck", DataPath("acteck_cw760.csv")});
  }
  std::string WriteFile(const std::string& name, const std::string& text) {
    std::string path = (dir_.path() / name).string();
    std::ofstream(path) << text;
    return path;
  }
};

TEST_F(CliTest, TrainJsonHoldsTheModelAndItsFigures) {
  Calibrate();
  json t = CtlJson({"train", "acteck", "--method", "fixed", "--features", "x,y,z,lux"});
  EXPECT_EQ(t["version"], 1);
  ASSERT_EQ(t["ranges"].size(), 3u);
  const json& r1 = t["ranges"][0];
  EXPECT_EQ(r1["lux_lo"], 0.0);
  EXPECT_EQ(r1["lux_hi"], 165.0);
  EXPECT_EQ(r1["samples"], 15);
  EXPECT_NEAR(r1["coef"]["intercept"].get<double>(), 28.77, 0.005);
  EXPECT_NEAR(r1["coef"]["z"].get<double>(), 0.74884, 5e-6);
  EXPECT_TRUE(r1.contains("r2"));
  EXPECT_TRUE(r1.contains("mae_mm"));
  EXPECT_TRUE(t["ranges"][2]["lux_hi"].is_null());
  EXPECT_NEAR(t["simple"]["coef"]["lux"].get<double>(), -0.02785, 5e-6);
  EXPECT_NEAR(t["simple"]["r2"].get<double>(), 0.9989, 5e-5);
  EXPECT_NEAR(t["raw_mae_mm"].get<double>(), 133.385, 5e-4);
  EXPECT_NEAR(t["corrected_mae_mm"].get<double>(), 2.225, 5e-4);
  EXPECT_NEAR(t["holdout"]["simple_mae_mm"].get<double>(), 3.302, 5e-4);
  EXPECT_NEAR(t["holdout"]["ranged_mae_mm"].get<double>(), 4.027, 5e-4);
}

TEST_F(CliTest, SkippedRangeCarriesItsReason) {
  CtlJson({"camera", "add", "acteck", "--ranges", "165,200"});
  std::ifstream in(DataPath("acteck_cw760.csv"));
  std::string line, half;
  for (int i = 0; std::getline(in, line); ++i) {
    if (i == 0 || i % 2 == 1) half += line + "\n";  // header, then rows 1, 3, 5, ...
  }
  CtlJson({"upload", "acteck", WriteFile("half.csv", half)});
  json t = CtlJson({"train", "acteck", "--method", "fixed", "--features", "x,y,z,lux"});
  EXPECT_EQ(t["ranges"][1]["samples"], 4);
  EXPECT_NE(t["ranges"][1]["skipped"].get<std::string>().find("too few samples: 4"),
            std::string::npos);
  EXPECT_FALSE(t["ranges"][1].contains("coef"));
  EXPECT_NEAR(t["ranges"][2]["coef"]["intercept"].get<double>(), 228.8, 0.05);
}

TEST_F(CliTest, PredictJsonAndHumanOutput) {
  Calibrate();
  CtlJson({"train", "acteck", "--method", "fixed", "--features", "x,y,z,lux"});
  json p = CtlJson({"predict", "acteck", "--x", "-13.212406", "--y", "23.5685584", "--z",
                    "322.78812", "--lux", "250"});
  EXPECT_EQ(p["version"], 1);
  EXPECT_EQ(p["range"], 2);
  EXPECT_EQ(p["measured_z_mm"], 322.78812);
  EXPECT_NEAR(p["z_mm"].get<double>(), 250, 3);
  EXPECT_EQ(p["extrapolated"], false);

  CommandResult human = Ctl({"predict", "acteck", "--x", "-13.2", "--y", "23.6", "--z",
                             "322.8", "--lux", "250"});
  EXPECT_EQ(human.exit_code, 0);
  EXPECT_NE(human.out.find("corrected z 25"), std::string::npos) << human.out;
}

TEST_F(CliTest, UploadWithAnIdempotencyKeyStoresOnce) {
  CtlJson({"camera", "add", "acteck", "--ranges", "165,200"});
  const std::string csv = DataPath("acteck_cw760.csv");
  json first = CtlJson({"upload", "acteck", csv, "--idempotency-key", "rail-run-7"});
  EXPECT_EQ(first["replayed"], false);
  json again = CtlJson({"upload", "acteck", csv, "--idempotency-key", "rail-run-7"});
  EXPECT_EQ(again["replayed"], true);
  EXPECT_EQ(again["run_id"], first["run_id"]);
  EXPECT_EQ(again["accepted"], 41);
  CommandResult text = Ctl({"upload", "acteck", csv, "--idempotency-key", "rail-run-7"});
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("was already stored with this idempotency key"),
            std::string::npos)
      << text.out;
  json runs = CtlJson({"runs", "acteck"});
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["idempotency_key"], "rail-run-7");
}

TEST_F(CliTest, RunsAndModelsListings) {
  Calibrate();
  json runs = CtlJson({"runs", "acteck"});
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["samples"], 41);
  EXPECT_EQ(runs[0]["lux_min"], 26.0);
  EXPECT_EQ(runs[0]["source_file"], "acteck_cw760.csv");
  CtlJson({"train", "acteck", "--method", "fixed", "--features", "x,y,z,lux"});
  CtlJson({"train", "acteck", "--method", "fixed", "--features", "x,y,z,lux",
           "--single-range"});
  json models = CtlJson({"models", "acteck"});
  ASSERT_EQ(models.size(), 2u);
  EXPECT_EQ(models[1]["version"], 2);
  EXPECT_EQ(models[1]["ranges"].size(), 1u);
  json one = CtlJson({"models", "acteck", "--version", "1"});
  EXPECT_EQ(one["ranges"].size(), 3u);
  json cameras = CtlJson({"camera", "list"});
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_EQ(cameras[0]["serving_version"],
            1);  // a later version serves only when activated
  EXPECT_EQ(CtlJson({"models", "list", "acteck"}).size(), 2u);
  json moved = CtlJson({"models", "activate", "acteck", "2"});
  EXPECT_EQ(moved["version"], 2);
  EXPECT_EQ(moved["previous_version"], 1);
  EXPECT_EQ(CtlJson({"camera", "list"})[0]["serving_version"], 2);
  EXPECT_EQ(CtlJson({"models", "show", "acteck", "2"})["aliases"], json({"production"}));
  json evaluated =
      CtlJson({"evaluate", "acteck", DataPath("acteck_cw760.csv"), "--version", "1"});
  EXPECT_EQ(evaluated["predictions"].size(), 41u);
  EXPECT_NEAR(evaluated["corrected_mae_mm"].get<double>(), 2.225, 5e-4);
}

TEST_F(CliTest, ErrorsExitNonZeroWithCodeAndMessage) {
  CommandResult r =
      Ctl({"predict", "ghost", "--x", "0", "--y", "0", "--z", "500", "--lux", "100"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("NOT_FOUND: camera 'ghost' is not registered"), std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty());

  Calibrate();
  CtlJson({"train", "acteck", "--method", "fixed", "--features", "x,y,z,lux"});
  r = Ctl({"predict", "acteck", "--x", "0", "--y", "0", "--z", "5000", "--lux", "100",
           "--json"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("OUT_OF_RANGE"), std::string::npos) << r.err;
  // The reason a script acts on, on stderr and as the one JSON document on stdout.
  EXPECT_NE(r.err.find("  reason: OUTSIDE_DEPTH_SPAN (axis z, value 5000"),
            std::string::npos)
      << r.err;
  json error = json::parse(r.out)["error"];
  EXPECT_EQ(error["code"], "OUT_OF_RANGE");
  EXPECT_EQ(error["code_number"], 11);
  EXPECT_EQ(error["reason"], "OUTSIDE_DEPTH_SPAN");
  EXPECT_EQ(error["metadata"]["axis"], "z");
  EXPECT_EQ(error["metadata"]["value"], "5000");
  EXPECT_LT(std::stod(error["metadata"]["hi"].get<std::string>()), 5000);
  json allowed = CtlJson({"predict", "acteck", "--x", "0", "--y", "0", "--z", "5000",
                          "--lux", "100", "--allow-extrapolation"});
  EXPECT_EQ(allowed["extrapolated"], true);

  r = Ctl({"camera", "add", "bad/id"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("INVALID_ARGUMENT: camera id 'bad/id'"), std::string::npos)
      << r.err;
}

TEST_F(CliTest, MalformedCsvNamesLineAndColumn) {
  CtlJson({"camera", "add", "acteck"});
  std::string path = WriteFile(
      "bad.csv",
      "true_x_mm,true_y_mm,true_z_mm,measured_x_mm,measured_y_mm,measured_z_mm,lux\n"
      "0,0,250,-13.2,23.5,322.7,250\n"
      "0,0,260,-13.1,24.1,33x4.8,232\n");
  CommandResult r = Ctl({"upload", "acteck", path});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("line 3, column 'measured_z_mm': '33x4.8' is not a number"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(CtlJson({"runs", "acteck"}).size(), 0u);
}

TEST_F(CliTest, InvalidRowsRejectOrSkip) {
  CtlJson({"camera", "add", "acteck"});
  std::string path = WriteFile(
      "neg.csv",
      "lux,true_x_mm,true_y_mm,true_z_mm,measured_x_mm,measured_y_mm,measured_z_mm\n"
      "250,0,0,250,-13.2,23.5,322.7\n"
      "-4,0,0,260,-13.1,24.1,334.8\n");
  CommandResult r = Ctl({"upload", "acteck", path});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("INVALID_ARGUMENT: run rejected, nothing stored"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("sample 2 lux: -4 is negative"), std::string::npos) << r.err;
  json skipped = CtlJson({"upload", "acteck", path, "--skip-invalid"});
  EXPECT_EQ(skipped["accepted"], 1);
  EXPECT_EQ(skipped["rejected"], 1);
  EXPECT_EQ(skipped["errors"][0]["row"], 2);
}

TEST_F(CliTest, DeleteCameraCascades) {
  Calibrate();
  CtlJson({"train", "acteck", "--method", "fixed", "--features", "x,y,z,lux"});
  json d = CtlJson({"camera", "delete", "acteck"});
  EXPECT_EQ(d["runs_deleted"], 1);
  EXPECT_EQ(d["versions_deleted"], 1);
  EXPECT_EQ(CtlJson({"camera", "list"}).size(), 0u);
}

// The default training: every candidate with in-sample, held-out and nested figures;
// the served one wins on nested held-out error (on this run, the simple model).
TEST_F(CliTest, TrainServesTheCandidateOfLowestNestedError) {
  Calibrate();
  json t = CtlJson({"train", "acteck"});
  ASSERT_TRUE(t["candidates"].is_array());
  // simple, fixed, fixed-shrunk and auto x 4 feature sets
  EXPECT_EQ(t["candidates"].size(), 16u);
  double best_simple_or_fixed = 1e9;
  for (const json& m : t["methods"]) {
    if (m["method"] != "auto")
      best_simple_or_fixed =
          std::min(best_simple_or_fixed, m["nested_mae_mm"].get<double>());
  }
  EXPECT_LE(t["nested_mae_mm"].get<double>(), best_simple_or_fixed);
  // x and y left out (the rail never moved them): ranges searched on z and lux serve.
  EXPECT_EQ(t["served"], "auto");
  EXPECT_EQ(t["ranges"].size(), 3u);
  int served = 0;
  for (const json& c : t["candidates"]) {
    for (const char* key : {"method", "boundaries", "features", "mae_mm",
                            "holdout_mae_mm", "nested_mae_mm", "stops", "shrink"}) {
      EXPECT_TRUE(c.contains(key)) << key;
    }
    if (c["method"] == "fixed-shrunk") {  // one of the strengths tried
      EXPECT_GE(c["shrink"].get<double>(), 0);
      EXPECT_LE(c["shrink"].get<double>(), 30);
    }
    if (c["served"].get<bool>()) {
      ++served;
      EXPECT_EQ(c["method"], t["served"]);
      EXPECT_DOUBLE_EQ(c["mae_mm"].get<double>(), t["corrected_mae_mm"].get<double>());
    }
  }
  EXPECT_EQ(served, 1);
  // 95% intervals from 41 held-out stops: coverage within the binomial noise of 95%
  // (two standard deviations: 0.95 +- 0.068).
  double coverage = t["coverage"].get<double>();
  EXPECT_NEAR(coverage, 0.95, 2 * std::sqrt(0.95 * 0.05 / 41)) << coverage;
  // The same coverage within each third of the depth span and each light range: the
  // groups hold every held-out stop.
  for (const char* key : {"coverage_by_depth", "coverage_by_range"}) {
    int64_t stops = 0;
    for (const json& g : t[key]) {
      stops += g["count"].get<int64_t>();
      for (const char* field : {"label", "lo", "hi", "coverage", "mean_half_width_mm"})
        EXPECT_TRUE(g.contains(field)) << key << " " << field;
    }
    EXPECT_EQ(stops, 41) << key;
  }
  EXPECT_EQ(t["coverage_by_depth"].size(), 3u);
  EXPECT_EQ(t["coverage_by_range"].size(), 3u);            // the served 97, 186.5 lux
  EXPECT_TRUE(t["coverage_by_range"][2]["hi"].is_null());  // open-ended
  EXPECT_FALSE(t["lateral"]["x"]["corrected"].get<bool>());
  EXPECT_NE(t["lateral"]["x"]["note"].get<std::string>().find("passes through"),
            std::string::npos);

  CommandResult human = Ctl({"models", "acteck", "--version", "1"});
  EXPECT_NE(human.out.find("candidates"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("by depth: near ["), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("by light: 0 [0, 97) lux"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("<- serves"), std::string::npos) << human.out;

  json forced = CtlJson({"train", "acteck", "--method", "auto"});
  EXPECT_EQ(forced["served"], "auto");
  for (const json& c : forced["candidates"]) EXPECT_EQ(c["method"], "auto");
  CommandResult bad = Ctl({"train", "acteck", "--method", "best"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("INVALID_ARGUMENT"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("simple"), std::string::npos) << bad.err;
  CommandResult bad_features = Ctl({"train", "acteck", "--features", "x,y,lux"});
  EXPECT_NE(bad_features.exit_code, 0);
  EXPECT_NE(bad_features.err.find("lacks 'z'"), std::string::npos) << bad_features.err;
}

TEST_F(CliTest, PredictGivesAnIntervalAtTheAskedConfidence) {
  Calibrate();
  CtlJson({"train", "acteck"});
  const std::vector<std::string> at = {"predict", "acteck", "--x", "-13",   "--y",
                                       "38",      "--z",    "600", "--lux", "180"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = at;
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  json p = CtlJson(at);
  ASSERT_FALSE(p["z_lo_mm"].is_null());
  EXPECT_DOUBLE_EQ(p["confidence"].get<double>(), 0.95);
  EXPECT_LT(p["z_lo_mm"].get<double>(), p["z_mm"].get<double>());
  EXPECT_GT(p["z_hi_mm"].get<double>(), p["z_mm"].get<double>());
  EXPECT_FALSE(p["x_corrected"].get<bool>());
  // Passed through along the measured ray: x/z as measured.
  EXPECT_NEAR(p["x_mm"].get<double>() / p["z_mm"].get<double>(), -13.0 / 600, 1e-12);
  json narrow = CtlJson(with({"--confidence", "0.5"}));
  EXPECT_LT(narrow["z_hi_mm"].get<double>() - narrow["z_lo_mm"].get<double>(),
            p["z_hi_mm"].get<double>() - p["z_lo_mm"].get<double>());
  // 41 held-out residuals cannot give a 99% interval (that needs 99).
  CommandResult too_sure = Ctl(with({"--confidence", "0.99"}));
  EXPECT_NE(too_sure.exit_code, 0);
  EXPECT_NE(too_sure.err.find("FAILED_PRECONDITION"), std::string::npos) << too_sure.err;
  EXPECT_NE(too_sure.err.find("99 held-out residuals"), std::string::npos)
      << too_sure.err;
  CommandResult bad = Ctl(with({"--confidence", "1.5"}));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("INVALID_ARGUMENT"), std::string::npos) << bad.err;
  CommandResult human = Ctl(at);
  EXPECT_NE(human.out.find("95% interval"), std::string::npos) << human.out;
}

// A rail that moves the marker sideways as well as in depth: x and y are corrected like
// z, and the model and every answer say so; a rail that does not move y passes y through.
TEST_F(CliTest, LateralRunsCorrectXAndSayWhatPassesThrough) {
  CtlJson({"camera", "add", "side", "--single-range"});
  // The tracker reads x 4% wide and 3 mm off, y as it is; z 3% too far. Stops on a
  // grid of x and z, under light that does not follow either.
  std::string csv =
      "true_x_mm,true_y_mm,true_z_mm,measured_x_mm,measured_y_mm,"
      "measured_z_mm,lux\n";
  int i = 0;
  for (double x = -60; x <= 60; x += 30) {
    for (double z = 300; z <= 700; z += 100, ++i) {
      double wobble = 0.3 * ((i * 7) % 5 - 2);
      char row[200];
      std::snprintf(row, sizeof row, "%g,0,%g,%.4f,%.4f,%.4f,%g\n", x, z,
                    1.04 * x + 3 + wobble, 0.1 * (i % 3), 1.03 * z + 2 * wobble,
                    60.0 + 40 * (i % 4));
      csv += row;
    }
  }
  CtlJson({"upload", "side", WriteFile("side.csv", csv)});
  json t = CtlJson({"train", "side", "--method", "simple"});
  EXPECT_TRUE(t["lateral"]["x"]["corrected"].get<bool>()) << t["lateral"].dump();
  EXPECT_NE(t["lateral"]["x"]["note"].get<std::string>().find("corrected in 1 of 1"),
            std::string::npos)
      << t["lateral"]["x"]["note"];
  EXPECT_FALSE(t["lateral"]["y"]["corrected"].get<bool>());
  EXPECT_NE(t["lateral"]["y"]["note"].get<std::string>().find("passes through"),
            std::string::npos);

  // A marker at true x 45, z 550: measured x 49.8 is corrected back to about 45.
  json p = CtlJson(
      {"predict", "side", "--x", "49.8", "--y", "0.1", "--z", "566.5", "--lux", "100"});
  EXPECT_TRUE(p["x_corrected"].get<bool>());
  EXPECT_FALSE(p["y_corrected"].get<bool>());
  EXPECT_NEAR(p["x_mm"].get<double>(), 45, 1.0);
  EXPECT_NEAR(p["y_mm"].get<double>() / p["z_mm"].get<double>(), 0.1 / 566.5, 1e-12);
  EXPECT_NEAR(p["z_mm"].get<double>(), 550, 2.0);
  CommandResult human = Ctl(
      {"predict", "side", "--x", "49.8", "--y", "0.1", "--z", "566.5", "--lux", "100"});
  EXPECT_NE(human.out.find("y passed through along the measured ray"), std::string::npos)
      << human.out;
}

// The report in a real browser: every chart drew and its figures table is the
// version's figures.
TEST_F(CliTest, ReportRendersOfflineWithTheVersionsFigures) {
  Calibrate();
  CtlJson({"train", "acteck"});
  json v = CtlJson({"models", "acteck", "--version", "1"});
  std::string out = (dir_.path() / "report.html").string();
  json r = CtlJson({"report", "acteck", "--out", out});
  EXPECT_EQ(r["samples"], 41);
  testing::ReportCheck check = testing::CheckReportHtml(out);
  ASSERT_TRUE(check.ok()) << check.Describe();
  ASSERT_EQ(check.charts.size(), 7u) << check.Describe();
  for (const auto& c : check.charts) {
    EXPECT_TRUE(c.drawn) << c.id;
    EXPECT_GE(c.points, 41) << c.id;
  }
  // The first line in words: the light, depth and image span the version answers, and
  // its nested MAE.
  char nested[32];
  std::snprintf(nested, sizeof nested, "%.3g", v["nested_mae_mm"].get<double>());
  EXPECT_NE(check.dom.find("<p class=\"verdict\">Version 1 answers "), std::string::npos);
  EXPECT_NE(check.dom.find("(elsewhere in the image it refuses)"), std::string::npos);
  EXPECT_NE(check.dom.find("off by " + std::string(nested) + " mm on average"),
            std::string::npos)
      << nested;
  // The scales the interval was judged on, the served one marked, and the stops every
  // method was judged on.
  std::ifstream page(out);
  const std::string html((std::istreambuf_iterator<char>(page)), {});
  const std::string scale = v["interval"]["scale"]["kind"].get<std::string>();
  EXPECT_NE(html.find("<tr class=\"served\"><td class=\"text\">" + scale + "</td>"),
            std::string::npos);
  EXPECT_NE(html.find("id=\"methods-table\""), std::string::npos);
  EXPECT_NE(html.find("<th class=\"text\">stops judged</th>"), std::string::npos);
  auto cell = [&](const std::string& model, const std::string& key) {
    auto row = check.figures.find(model);
    if (row == check.figures.end() || !row->second.count(key) || !row->second.at(key))
      return std::nan("");
    return *row->second.at(key);
  };
  EXPECT_DOUBLE_EQ(cell("raw tracker", "mae_mm"), v["raw_mae_mm"].get<double>());
  EXPECT_DOUBLE_EQ(cell("published simple", "holdout_mae_mm"),
                   v["holdout"]["simple_mae_mm"].get<double>());
  const std::string served = "served: " + v["served"].get<std::string>();
  EXPECT_DOUBLE_EQ(cell(served, "mae_mm"), v["corrected_mae_mm"].get<double>());
  EXPECT_DOUBLE_EQ(cell(served, "holdout_mae_mm"),
                   v["holdout"]["ranged_mae_mm"].get<double>());
  EXPECT_DOUBLE_EQ(cell(served, "nested_mae_mm"), v["nested_mae_mm"].get<double>());
  for (const json& c : v["candidates"]) {
    if (c["method"] == "fixed" && c["features"].size() == 4) {
      EXPECT_DOUBLE_EQ(cell("per-range 165,200", "holdout_mae_mm"),
                       c["holdout_mae_mm"].get<double>());
      EXPECT_DOUBLE_EQ(cell("per-range 165,200", "nested_mae_mm"),
                       c["nested_mae_mm"].get<double>());
    }
  }
  CommandResult missing = Ctl({"report", "acteck", "--version", "7", "--out", out});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("NOT_FOUND"), std::string::npos) << missing.err;
}

TEST_F(CliTest, HealthReportsServing) {
  json h = CtlJson({"health"});
  EXPECT_EQ(h["status"], "SERVING");
}

TEST(CliOffline, UnreachableServerIsUnavailable) {
  CommandResult r = RunCtl("127.0.0.1:1", {"camera", "list", "--timeout-ms", "2000"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("UNAVAILABLE"), std::string::npos) << r.err;
  // And says what to do about it.
  EXPECT_NE(
      r.err.find("is luxpose-server running at '127.0.0.1:1'? give its address with "
                 "--server HOST:PORT or LUXPOSE_SERVER"),
      std::string::npos)
      << r.err;
}

// The bundled rail run and a robot's workspace: x and y were never moved (left out,
// said per feature), and the plan asks for rails at the lateral corners over the whole
// z and light range, and says how to save it for the rig.
TEST_F(CliTest, TrainSaysWhatWasLeftOutAndPlanSaysWhatToAdd) {
  ASSERT_EQ(Ctl({"camera", "add", "acteck", "--ranges", "165,200"}).exit_code, 0);
  ASSERT_EQ(Ctl({"upload", "acteck", testing::DataPath("acteck_cw760.csv")}).exit_code,
            0);
  auto trained = Ctl({"train", "acteck", "--json"});
  ASSERT_EQ(trained.exit_code, 0) << trained.err;
  nlohmann::json t = nlohmann::json::parse(trained.out);
  ASSERT_EQ(t["feature_support"].size(), 4u);
  EXPECT_EQ(t["feature_support"][0]["name"], "x");
  EXPECT_EQ(t["feature_support"][0]["identifiable"], false);
  EXPECT_EQ(t["feature_support"][2]["identifiable"], true);
  for (const auto& f : t["features"]) EXPECT_TRUE(f != "x" && f != "y") << t["features"];
  EXPECT_EQ(t["quarantined"], nullptr);
  // Each range says which light inside it no sample reached (answers there are refused).
  for (const auto& r : t["ranges"]) ASSERT_TRUE(r["untested_lux"].is_array()) << r;
  EXPECT_EQ(t["ranges"].back()["untested_lux"].back()[1], nullptr);  // up to inf
  auto text = Ctl({"models", "show", "acteck", "1"});
  EXPECT_NE(text.out.find("x left out: the runs moved it 0 mm"), std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("light not tested: "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("+ z2*measured_z^2"), std::string::npos) << text.out;

  const std::vector<std::string> workspace = {"plan",   "acteck", "--x-mm", "-60,60",
                                              "--y-mm", "-40,40", "--z-mm", "240,1040",
                                              "--lux",  "45,300"};
  auto args = workspace;
  args.push_back("--json");
  auto planned = Ctl(args);
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  nlohmann::json p = nlohmann::json::parse(planned.out);
  EXPECT_EQ(p["version"], 1);
  std::set<std::string> gaps;
  for (const auto& g : p["gaps"]) gaps.insert(g["what"].get<std::string>());
  // One rail on the axis: the image around its centre is all it tested.
  EXPECT_EQ(gaps.count("x/z"), 1u) << p["gaps"];
  EXPECT_EQ(gaps.count("y/z"), 1u) << p["gaps"];
  for (const std::string& g : gaps)
    EXPECT_TRUE(g == "x/z" || g == "y/z" || g == "z" || g == "lux") << g;
  ASSERT_GE(p["runs"].size(), 4u);
  size_t stops = 0;
  for (const auto& r : p["runs"]) {
    for (const char* key :
         {"x_mm", "y_mm", "z_from_mm", "z_to_mm", "z_step_mm", "lux_from", "lux_to"})
      EXPECT_TRUE(r.contains(key)) << key;
    EXPECT_EQ(r["z_from_mm"], 240);
    EXPECT_EQ(r["z_to_mm"], 1040);
    stops += 41;
  }
  EXPECT_EQ(p["stops"], stops);
  EXPECT_EQ(p["runs"][0]["x_mm"], -60);
  EXPECT_EQ(p["runs"][0]["y_mm"], -40);

  auto human = Ctl(workspace);
  ASSERT_EQ(human.exit_code, 0) << human.err;
  EXPECT_NE(human.out.find("  run01 at x -60, y -40 mm: z 240 to 1040 mm by 20, light "),
            std::string::npos)
      << human.out;
  EXPECT_NE(human.out.find("  luxposectl plan acteck --x-mm -60,60 --y-mm -40,40 --z-mm "
                           "240,1040 --lux 45,300 --z-step 20 --json > plan.json\n"),
            std::string::npos)
      << human.out;

  auto bad = Ctl({"plan", "acteck", "--x-mm", "60", "--y-mm", "-40,40", "--z-mm",
                  "240,1040", "--lux", "45,300"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--x-mm takes LO,HI"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace luxpose
