// The calibration report in a real browser: headless Chromium draws every chart of a
// report built from the bundled ACTECK run, offline, with the figures table intact; and
// the checker itself fails on a page whose canvas stays empty.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "client/report.h"
#include "formats/run_csv.h"
#include "testing/temp_dir.h"
#include "tests/report_check.h"

namespace luxpose {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CheckReportHtml;
using testing::ReportCheck;
using testing::ReportCheckOptions;
using testing::TempDir;

const std::vector<double> kBoundaries = {165, 200};

// A file in a fresh temporary directory; the directory goes with the object.
class TempHtml {
 public:
  explicit TempHtml(const std::string& html) {
    path_ = dir_.path() / "report.html";
    std::ofstream(path_, std::ios::binary) << html;
  }
  std::string path() const { return path_.string(); }

 private:
  TempDir dir_;
  fs::path path_;
};

// Least squares of true z on [1, x, y, z, lux] as measured.
struct Fit {
  Eigen::VectorXd beta;
  double Predict(const Sample& s) const {
    return beta[0] + beta[1] * s.measured.x_mm + beta[2] * s.measured.y_mm +
           beta[3] * s.measured.z_mm + beta[4] * s.measured.lux;
  }
};

Fit FitSamples(const std::vector<Sample>& samples) {
  Eigen::MatrixXd a(samples.size(), 5);
  Eigen::VectorXd b(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    a.row(i) << 1, s.measured.x_mm, s.measured.y_mm, s.measured.z_mm, s.measured.lux;
    b[i] = s.true_z_mm;
  }
  return {a.colPivHouseholderQr().solve(b)};
}

int RangeOf(double lux) {
  return static_cast<int>(std::upper_bound(kBoundaries.begin(), kBoundaries.end(), lux) -
                          kBoundaries.begin());
}

// In-sample and leave-one-out predictions of one fit per group (all samples in group 0
// for the simple model, the light range for the per-range one).
struct Predictions {
  std::vector<double> in_sample;
  std::vector<double> held_out;
};

Predictions Predict(const std::vector<Sample>& samples, const std::vector<int>& group) {
  Predictions p{std::vector<double>(samples.size()), std::vector<double>(samples.size())};
  for (int g = 0; g <= *std::max_element(group.begin(), group.end()); ++g) {
    std::vector<size_t> members;
    for (size_t i = 0; i < samples.size(); ++i) {
      if (group[i] == g) members.push_back(i);
    }
    std::vector<Sample> all;
    for (size_t i : members) all.push_back(samples[i]);
    Fit fit = FitSamples(all);
    for (size_t k = 0; k < members.size(); ++k) {
      std::vector<Sample> rest = all;
      rest.erase(rest.begin() + k);
      p.in_sample[members[k]] = fit.Predict(samples[members[k]]);
      p.held_out[members[k]] = FitSamples(rest).Predict(samples[members[k]]);
    }
  }
  return p;
}

json Figures(const std::string& model, const std::vector<Sample>& samples,
             const std::vector<double>& in_sample, const std::vector<double>& held_out) {
  double abs_sum = 0, sq_sum = 0, held_sum = 0, mean = 0, total = 0;
  for (const Sample& s : samples) mean += s.true_z_mm / samples.size();
  for (size_t i = 0; i < samples.size(); ++i) {
    double e = in_sample[i] - samples[i].true_z_mm;
    abs_sum += std::abs(e);
    sq_sum += e * e;
    held_sum += std::abs(held_out[i] - samples[i].true_z_mm);
    total += (samples[i].true_z_mm - mean) * (samples[i].true_z_mm - mean);
  }
  const double n = samples.size();
  return {{"model", model},
          {"samples", samples.size()},
          {"mae_mm", abs_sum / n},
          {"rmse_mm", std::sqrt(sq_sum / n)},
          {"r2", 1 - sq_sum / total},
          {"holdout_mae_mm", held_sum / n},
          {"nested_mae_mm", held_sum / n}};
}

// A report document from the bundled run, serving the per-range model (or the simple
// one), with a 95% interval from the served held-out residuals.
json ActeckReport(bool serve_ranges) {
  Result<std::vector<Sample>> run = ReadRunCsv(LUXPOSE_DATA_DIR "/acteck_cw760.csv");
  if (!run.ok()) {
    ADD_FAILURE() << run.status().ToString();
    return json::object();
  }
  const std::vector<Sample>& samples = run.value();
  const size_t n = samples.size();
  std::vector<int> range(n);
  std::vector<double> raw(n);
  for (size_t i = 0; i < n; ++i) {
    range[i] = RangeOf(samples[i].measured.lux);
    raw[i] = samples[i].measured.z_mm;
  }
  const Predictions simple = Predict(samples, std::vector<int>(n, 0));
  const Predictions ranged = Predict(samples, range);
  const Predictions& served = serve_ranges ? ranged : simple;

  std::vector<double> abs_residuals;
  for (size_t i = 0; i < n; ++i) {
    abs_residuals.push_back(std::abs(served.held_out[i] - samples[i].true_z_mm));
  }
  std::sort(abs_residuals.begin(), abs_residuals.end());
  const double half_width = abs_residuals[static_cast<size_t>(std::ceil(0.95 * n)) - 1];

  json rows = json::array();
  int inside = 0;
  for (size_t i = 0; i < n; ++i) {
    const Sample& s = samples[i];
    inside += std::abs(served.held_out[i] - s.true_z_mm) <= half_width;
    rows.push_back({{"stop", i + 1},
                    {"lux", s.measured.lux},
                    {"true_z_mm", s.true_z_mm},
                    {"raw_z_mm", raw[i]},
                    {"raw_x_mm", s.measured.x_mm},
                    {"raw_y_mm", s.measured.y_mm},
                    {"simple_z_mm", simple.in_sample[i]},
                    {"simple_holdout_z_mm", simple.held_out[i]},
                    {"ranged_z_mm", ranged.in_sample[i]},
                    {"ranged_holdout_z_mm", ranged.held_out[i]},
                    {"ranged_range", range[i]},
                    {"served_holdout_z_mm", served.held_out[i]},
                    {"served_range", serve_ranges ? range[i] : 0},
                    {"z_lo_mm", served.held_out[i] - half_width},
                    {"z_hi_mm", served.held_out[i] + half_width}});
  }
  const json features = {"x", "y", "z", "lux"};
  const json served_boundaries = serve_ranges ? json(kBoundaries) : json::array();
  const std::string served_name = serve_ranges ? "per-range 165,200" : "simple";
  json figures = {
      Figures("raw tracker", samples, raw, raw),
      Figures("simple", samples, simple.in_sample, simple.held_out),
      Figures("per-range 165,200", samples, ranged.in_sample, ranged.held_out),
      Figures("served: " + served_name, samples, served.in_sample, served.held_out)};
  json candidates = json::array();
  for (int k = 0; k < 2; ++k) {
    const bool ranges = k == 1;
    const json& f = figures[1 + k];
    candidates.push_back({{"method", ranges ? "fixed" : "simple"},
                          {"boundaries_lux", ranges ? json(kBoundaries) : json::array()},
                          {"features", features},
                          {"mae_mm", f["mae_mm"]},
                          {"holdout_mae_mm", f["holdout_mae_mm"]},
                          {"nested_mae_mm", f["nested_mae_mm"]},
                          {"served", ranges == serve_ranges}});
  }
  return {{"camera_id", "acteck-cw760"},
          {"verdict", "Version 1 answers 46 to 310 lux."},
          {"version", 1},
          {"trained_at_unix", 1765500000},
          {"server_build", "luxpose 0.1.0 (test)"},
          {"sample_count", n},
          {"run_ids", {1}},
          {"served",
           {{"method", serve_ranges ? "fixed" : "simple"},
            {"boundaries_lux", served_boundaries},
            {"features", features}}},
          {"fixed_boundaries_lux", kBoundaries},
          {"interval",
           {{"confidence", 0.95},
            {"half_width_mm", half_width},
            {"coverage", static_cast<double>(inside) / n},
            {"holdout_samples", n}}},
          {"lateral",
           {{"x", "passed through: true x does not vary in the run"},
            {"y", "passed through: true y does not vary in the run"}}},
          {"figures", figures},
          {"candidates", candidates},
          {"samples", rows}};
}

bool Present(const json& sample, const char* key) {
  return sample.contains(key) && sample[key].is_number();
}

// The points each chart should draw: samples where both coordinates are numbers.
int CountPoints(const json& doc, const std::vector<std::vector<const char*>>& series) {
  int points = 0;
  for (const json& s : doc["samples"]) {
    for (const auto& keys : series) {
      points += std::all_of(keys.begin(), keys.end(),
                            [&](const char* k) { return Present(s, k); });
    }
  }
  return points;
}

void ExpectAllChartsDrawn(const json& doc, const ReportCheck& check) {
  ASSERT_TRUE(check.ok()) << check.Describe();
  const std::vector<std::pair<std::string, std::vector<std::vector<const char*>>>>
      expected = {
          {"chart-raw-error", {{"true_z_mm", "raw_z_mm"}}},
          {"chart-corrected-error",
           {{"true_z_mm", "simple_z_mm"},
            {"true_z_mm", "simple_holdout_z_mm"},
            {"true_z_mm", "ranged_z_mm"},
            {"true_z_mm", "ranged_holdout_z_mm"},
            {"true_z_mm", "served_holdout_z_mm"}}},
          {"chart-residual-lux", {{"lux", "true_z_mm", "served_holdout_z_mm"}}},
          {"chart-coverage", {{"true_z_mm", "served_holdout_z_mm"}}},
          {"chart-width-depth", {{"true_z_mm", "z_hi_mm", "served_holdout_z_mm"}}},
          {"chart-domain", {{"lux", "raw_z_mm"}}},
          {"chart-image", {{"raw_x_mm", "raw_y_mm", "raw_z_mm"}}}};
  for (const auto& [id, series] : expected) {
    const testing::ChartCheck* chart = check.chart(id);
    ASSERT_NE(chart, nullptr) << id << "\n" << check.Describe();
    EXPECT_TRUE(chart->drawn) << check.Describe();
    EXPECT_EQ(chart->points, CountPoints(doc, series)) << id;
  }
}

// Whether the page refers to anything on the network: a src or href with a scheme of
// http(s) or a protocol-relative "//", or a script loaded from a file at all.
std::vector<std::string> ExternalReferences(const std::string& html) {
  std::string lower = html;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  std::vector<std::string> found;
  for (const std::string attr : {"src", "href"}) {
    for (size_t at = lower.find(attr); at != std::string::npos;
         at = lower.find(attr, at + 1)) {
      size_t i = at + attr.size();
      while (i < lower.size() && std::isspace(static_cast<unsigned char>(lower[i]))) ++i;
      if (i >= lower.size() || lower[i] != '=') continue;
      ++i;
      while (i < lower.size() && (std::isspace(static_cast<unsigned char>(lower[i])) ||
                                  lower[i] == '"' || lower[i] == '\'')) {
        ++i;
      }
      std::string value = lower.substr(i, 8);
      if (value.starts_with("http://") || value.starts_with("https://") ||
          value.starts_with("//")) {
        found.push_back(html.substr(at, 60));
      }
    }
  }
  for (size_t at = lower.find("<script"); at != std::string::npos;
       at = lower.find("<script", at + 1)) {
    std::string tag = lower.substr(at, lower.find('>', at) - at);
    if (tag.find(" src") != std::string::npos) found.push_back(tag);
  }
  return found;
}

TEST(ReportRenderTest, EveryChartOfTheActeckReportDrawsOffline) {
  const json doc = ActeckReport(/*serve_ranges=*/true);
  const std::string html = RenderReportHtml(doc);
  EXPECT_EQ(ExternalReferences(html), std::vector<std::string>{});
  TempHtml file(html);

  ReportCheck check = CheckReportHtml(file.path());
  std::cout << "render and check: " << check.seconds << " s\n";
  ExpectAllChartsDrawn(doc, check);
  // The first line, as the document gives it.
  EXPECT_NE(check.dom.find("<p class=\"verdict\">Version 1 answers 46 to 310 lux.</p>"),
            std::string::npos);
  // No verifications: no chart for them, and the page says how to make one.
  EXPECT_EQ(check.chart("chart-verifications"), nullptr);
  EXPECT_NE(
      check.dom.find("id=\"verification-note\">No verifications of this camera yet"),
      std::string::npos);
  EXPECT_NE(check.dom.find("id=\"extrinsics-none\""), std::string::npos);

  ASSERT_EQ(check.figures.size(), doc["figures"].size()) << check.Describe();
  for (const json& row : doc["figures"]) {
    const std::string model = row["model"];
    ASSERT_EQ(check.figures.count(model), 1u) << model;
    const auto& cells = check.figures.at(model);
    for (const char* key :
         {"samples", "mae_mm", "rmse_mm", "r2", "holdout_mae_mm", "nested_mae_mm"}) {
      ASSERT_EQ(cells.count(key), 1u) << model << " " << key;
      ASSERT_TRUE(cells.at(key).has_value()) << model << " " << key;
      EXPECT_EQ(*cells.at(key), row[key].get<double>()) << model << " " << key;
    }
  }
}

TEST(ReportRenderTest, NullsAndNoBoundariesStillDrawEveryChart) {
  json doc = ActeckReport(/*serve_ranges=*/false);
  ASSERT_TRUE(doc["served"]["boundaries_lux"].empty());
  const char* keys[] = {"raw_z_mm",
                        "simple_z_mm",
                        "simple_holdout_z_mm",
                        "ranged_z_mm",
                        "ranged_holdout_z_mm",
                        "served_holdout_z_mm",
                        "lux",
                        "z_lo_mm",
                        "z_hi_mm",
                        "served_range"};
  json& samples = doc["samples"];
  for (size_t i = 0; i < samples.size(); ++i) {
    // Every fourth sample loses one field, in turn; the first loses its truth.
    if (i % 4 == 0) samples[i][keys[(i / 4) % std::size(keys)]] = nullptr;
  }
  samples[0]["true_z_mm"] = nullptr;
  doc["figures"][0]["nested_mae_mm"] = nullptr;
  doc["interval"]["coverage"] = nullptr;
  doc["fixed_boundaries_lux"] = json::array();
  doc["trained_at_unix"] = nullptr;
  TempHtml file(RenderReportHtml(doc));

  ReportCheck check = CheckReportHtml(file.path());
  ExpectAllChartsDrawn(doc, check);
  EXPECT_FALSE(check.figures.at("raw tracker").at("nested_mae_mm").has_value());
}

// The verification history: every version's live error against time, a refusal
// (null error) left out.
TEST(ReportRenderTest, VerificationHistoryDrawsEveryVersion) {
  json doc = ActeckReport(/*serve_ranges=*/true);
  json& history = doc["verifications"];
  int drawable = 0;
  for (int i = 0; i < 40; ++i) {
    for (int version : {1, 2}) {
      const bool refused = i % 9 == 0 && version == 2;
      const double error = (version == 1 ? 2.0 : 9.0) * std::sin(0.7 * i) + (i > 20) * 6;
      history.push_back({{"at_unix", 1765929600.0 + 3600.0 * i},
                         {"version", version},
                         {"alias", version == 1 ? "production" : "shadow"},
                         {"z_error_mm", refused ? json(nullptr) : json(error)},
                         {"covered", std::abs(error) < 5}});
      drawable += !refused;
    }
  }
  doc["extrinsics"] = {{"angle_deg", 37.0},
                       {"axis", {0.27, -0.53, 0.8}},
                       {"translation_mm", {412.5, -233.1, 87.9}},
                       {"scale", 1},
                       {"source", "pairs"},
                       {"pairs", 3},
                       {"rms_mm", 0.05},
                       {"max_residual_mm", 0.08},
                       {"residuals_mm", {0.01, 0.08, 0.04}},
                       {"set_by", "op-1"},
                       {"set_at_unix", 1765929600}};
  TempHtml file(RenderReportHtml(doc));
  ReportCheckOptions options;
  options.expected_charts.push_back("chart-verifications");
  ReportCheck check = CheckReportHtml(file.path(), options);
  ExpectAllChartsDrawn(doc, check);
  const testing::ChartCheck* chart = check.chart("chart-verifications");
  ASSERT_NE(chart, nullptr) << check.Describe();
  EXPECT_TRUE(chart->drawn) << check.Describe();
  EXPECT_EQ(chart->points, drawable);
  // 39 hours of verifications: the axis in hours.
  for (const json& c : check.render_status["charts"]) {
    if (c.value("id", "") == "chart-verifications") {
      EXPECT_EQ(c.value("x_title", "").rfind("hours since ", 0), 0u) << c.dump();
    }
  }
  EXPECT_NE(check.dom.find("id=\"verification-note\">Measurements of known truth"),
            std::string::npos);
  // The extrinsics with each pair's residual.
  EXPECT_NE(check.dom.find("id=\"extrinsics-residuals\""), std::string::npos);
  EXPECT_NE(check.dom.find("37.0000"), std::string::npos);
}

// The labels and x-axis title a chart was drawn with, from the render status.
std::pair<std::vector<std::string>, std::string> LabelsOf(const ReportCheck& check,
                                                          const std::string& id) {
  for (const json& c : check.render_status["charts"]) {
    if (c.value("id", "") != id) continue;
    return {c.value("labels", std::vector<std::string>{}), c.value("x_title", "")};
  }
  return {};
}

// Numbers to their precision, headers over their columns, the served model among the
// corrected errors, and a verification axis in the unit of its span (57 s: seconds),
// the shadow's points drawn apart from production's.
TEST(ReportRenderTest, NumbersHeadersAndAxesReadAsTheyShould) {
  json doc = ActeckReport(/*serve_ranges=*/true);
  doc["served"]["boundaries_lux"] = {100.1, 232.14999999999998};
  doc["extrinsics"] = {{"angle_deg", 37.0},
                       {"axis", {0.26726124191242440, -0.53452248382484879, 0.8017837}},
                       {"translation_mm", {412.50000000000006, -233.1, 87.9}},
                       {"scale", 1},
                       {"source", "matrix"},
                       {"set_by", "op-1"},
                       {"set_at_unix", 1765929600}};
  for (int i = 0; i < 20; ++i) {
    for (int version : {1, 2}) {
      doc["verifications"].push_back({{"at_unix", 1765929600.0 + 3.0 * i},
                                      {"version", version},
                                      {"alias", version == 1 ? "production" : "shadow"},
                                      {"z_error_mm", 1.5 * std::sin(i)},
                                      {"covered", true}});
    }
  }
  TempHtml file(RenderReportHtml(doc));
  ReportCheckOptions options;
  options.expected_charts.push_back("chart-verifications");
  ReportCheck check = CheckReportHtml(file.path(), options);
  ASSERT_TRUE(check.ok()) << check.Describe();
  EXPECT_NE(check.dom.find("100.1, 232.15"), std::string::npos);
  // Nowhere in the page's text or the labels it drew (the data script keeps it exact).
  const std::string status = check.render_status.dump();
  EXPECT_EQ(status.find("232.1499"), std::string::npos) << status;
  EXPECT_NE(status.find("range 1 [100.1, 232.15) lux"), std::string::npos) << status;
  const std::string text = check.dom.substr(0, check.dom.find("id=\"report-data\""));
  EXPECT_EQ(text.find("232.1499"), std::string::npos);
  EXPECT_NE(check.dom.find("0.267261, -0.534522, 0.801784"), std::string::npos);
  EXPECT_NE(check.dom.find("412.5, -233.1, 87.9"), std::string::npos);
  EXPECT_NE(check.dom.find("<th class=\"text\">boundaries lux</th>"), std::string::npos);

  auto [corrected, corrected_x] = LabelsOf(check, "chart-corrected-error");
  EXPECT_NE(
      std::find(corrected.begin(), corrected.end(),
                "served (" + doc["served"]["method"].get<std::string>() + "), held-out"),
      corrected.end())
      << check.render_status.dump();
  auto [verification, verification_x] = LabelsOf(check, "chart-verifications");
  EXPECT_EQ(verification_x.rfind("seconds since ", 0), 0u) << verification_x;
  EXPECT_EQ(check.chart("chart-verifications")->points, 40);
}

TEST(ReportRenderTest, EmbeddedTextCannotEndTheScript) {
  json doc = ActeckReport(/*serve_ranges=*/false);
  doc["camera_id"] = "cam</script><script>document.title='owned'</script><!--";
  doc["lateral"]["x"] = "a <b> & \"c\"";
  const std::string html = RenderReportHtml(doc);
  size_t scripts = 0;
  for (size_t at = html.find("</script"); at != std::string::npos;
       at = html.find("</script", at + 1)) {
    ++scripts;
  }
  EXPECT_EQ(scripts, 4u);  // the error collector, the data, Chart.js, the charts
  EXPECT_EQ(html.find("<script>document.title"), std::string::npos);
  EXPECT_NE(html.find("cam&lt;/script&gt;"), std::string::npos);
}

TEST(ReportRenderTest, CheckerReportsAnEmptyCanvasAsBlank) {
  TempHtml file(R"(<!DOCTYPE html><html><body style="margin:0">
<h1>Nothing drawn</h1>
<div style="width:400px;height:300px"><canvas id="chart-empty" width="400" height="300"></canvas></div>
<pre id="render-status" hidden></pre>
<script>
  const r = document.getElementById('chart-empty').getBoundingClientRect();
  document.getElementById('render-status').textContent = JSON.stringify({
    charts: [{id: 'chart-empty', points: 0, x: r.left + scrollX, y: r.top + scrollY,
              w: r.width, h: r.height}],
    errors: [], page: {width: 1200, height: document.documentElement.scrollHeight}});
</script></body></html>)");
  ReportCheckOptions options;
  options.expected_charts = {"chart-empty"};
  options.expect_figures_table = false;

  ReportCheck check = CheckReportHtml(file.path(), options);
  const testing::ChartCheck* chart = check.chart("chart-empty");
  ASSERT_NE(chart, nullptr) << check.Describe();
  EXPECT_FALSE(chart->drawn);
  EXPECT_EQ(chart->ink_pixels, 0);
  EXPECT_EQ(chart->rect.width, 400);
  EXPECT_FALSE(check.ok());
  ASSERT_EQ(check.errors.size(), 1u) << check.Describe();
  EXPECT_NE(check.errors[0].find("chart-empty looks blank"), std::string::npos);
}

TEST(ReportRenderTest, CheckerReportsAPageWithoutRenderStatus) {
  TempHtml file("<!DOCTYPE html><html><body><p>no script ran</p></body></html>");
  ReportCheck check = CheckReportHtml(file.path());
  EXPECT_FALSE(check.ok());
  EXPECT_TRUE(check.charts.empty());
  EXPECT_FALSE(check.errors.empty());
}

}  // namespace
}  // namespace luxpose
