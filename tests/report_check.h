// Checks a calibration report (client/report.h) the way a reader sees it: in headless
// Chromium, offline.
//
// CheckReportHtml runs the browser twice on the file, each run in its own process group
// with its own temporary profile and a timeout: once with --dump-dom, to read the page's
// render status (<pre id="render-status">) and the figures table from the DOM as the
// browser left it, and once with --screenshot, a window as tall as the page, to look at
// the pixels of each chart's rectangle. A chart counts as drawn when its rectangle holds
// enough pixels that differ from its background, several distinct colours and some
// saturated (data-coloured) ones; how many data points it drew is what the page says.
//
// Errors are values in the result; nothing throws. Chromium's stderr is kept in the
// result for failure messages only. Safe to call from several threads (each call has its
// own temporary directory).
#pragma once

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace luxpose::testing {

struct ReportCheckOptions {
  // The browser. Empty: $LUXPOSE_CHROMIUM, else chromium, chromium-browser or
  // google-chrome on PATH.
  std::string chromium;
  int window_width = 1200;           // CSS px (device scale factor 1)
  std::chrono::seconds timeout{60};  // per browser run; then its group is killed
  // Charts the render status must list; the seven of the report by default.
  std::vector<std::string> expected_charts = {
      "chart-raw-error", "chart-corrected-error", "chart-residual-lux",
      "chart-coverage",  "chart-width-depth",     "chart-domain",
      "chart-image"};
  bool expect_figures_table = true;  // an error when <table id="figures-table"> is absent
  int min_ink_pixels = 1000;         // pixels differing from the chart's dominant colour
  int min_colors = 3;                // colours covering at least 20 pixels each
  int min_chromatic_pixels = 100;    // pixels with max - min channel >= 60
  // Where to keep the screenshot (PNG); empty: a temporary file, removed.
  std::string screenshot_path;
};

// A rectangle in screenshot pixels (= CSS px of the page).
struct PixelRect {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
};

struct ChartCheck {
  std::string id;
  int points = 0;            // data points the page reports it drew
  PixelRect rect;            // the canvas on the page
  int ink_pixels = 0;        // differing from the rectangle's dominant colour
  int colors = 0;            // distinct colours with at least 20 pixels
  int chromatic_pixels = 0;  // saturated pixels
  bool drawn = false;        // all three reach the options' minimums
};

struct ReportCheck {
  std::vector<ChartCheck> charts;  // in the order of the render status
  // The figures table: data-model of each row -> data-key -> data-value (nullopt when
  // empty or not a number).
  std::map<std::string, std::map<std::string, std::optional<double>>> figures;
  std::vector<std::string> page_errors;  // the render status's "errors" (JS exceptions)
  // What the check found wrong: a browser run that failed or timed out, no render
  // status, a missing or blank chart, an unreadable screenshot...
  std::vector<std::string> errors;
  nlohmann::json render_status;  // as the page wrote it (null when missing)
  std::string dom;               // the DOM as --dump-dom printed it
  std::string browser_log;       // Chromium's stderr of both runs
  double seconds = 0;            // wall time of the whole check

  bool ok() const { return errors.empty() && page_errors.empty(); }
  // The chart with this id, or nullptr.
  const ChartCheck* chart(std::string_view id) const;
  // Errors, page errors and one line per chart; with the browser log when not ok().
  std::string Describe() const;
};

// Renders the HTML file at `html_path` and checks it as described above.
ReportCheck CheckReportHtml(const std::string& html_path,
                            const ReportCheckOptions& options = {});

}  // namespace luxpose::testing
