#include "client/report.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <string_view>

// Generated at build time from client/report/ by embed_assets.cmake.
namespace luxpose::report_assets {
extern const std::string_view kTemplate;
extern const std::string_view kChartJs;
}  // namespace luxpose::report_assets

namespace luxpose {
namespace {

using nlohmann::json;

const json& Field(const json& object, const char* key) {
  static const json kNull;
  if (!object.is_object()) return kNull;
  auto it = object.find(key);
  return it == object.end() ? kNull : *it;
}

std::string Escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Dump(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

// A value as plain text: strings as they are, numbers to six significant digits
// (232.14999999999998 as 232.15, 165.0 as 165; whole numbers from a million as they
// are), lists joined with ", " ("none" when empty), null as "n/a".
std::string Plain(const json& value) {
  if (value.is_null()) return "n/a";
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) {
    const double v = value.get<double>();
    char text[64];
    std::snprintf(text, sizeof text, std::abs(v) < 1e6 ? "%.6g" : "%.0f", v);
    return text;
  }
  if (!value.is_array()) return Dump(value);
  if (value.empty()) return "none";
  std::string out;
  for (const json& item : value) {
    if (!out.empty()) out += ", ";
    out += Plain(item);
  }
  return out;
}

// A number with `digits` decimals (integers as they are); anything else as Plain.
std::string Fixed(const json& value, int digits) {
  if (!value.is_number_float()) return Plain(value);
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, value.get<double>());
  return text;
}

std::string Percent(const json& value) {
  if (!value.is_number()) return "n/a";
  return Fixed(json(value.get<double>() * 100), 1) + "%";
}

std::string UtcTime(const json& unix_seconds) {
  if (!unix_seconds.is_number()) return "n/a";
  std::time_t t = static_cast<std::time_t>(unix_seconds.get<double>());
  std::tm tm{};
  if (gmtime_r(&t, &tm) == nullptr) return "n/a";
  char text[64];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return text;
}

// A numeric table cell: formatted text, and the exact input number in data-value.
std::string NumberCell(const json& row, const char* key, int digits) {
  const json& value = Field(row, key);
  std::string exact = value.is_number() ? Dump(value) : "";
  return "<td data-key=\"" + std::string(key) + "\" data-value=\"" + exact + "\">" +
         Escape(Fixed(value, digits)) + "</td>";
}

std::string TextCell(const json& value) {
  return "<td class=\"text\">" + Escape(Plain(value)) + "</td>";
}

std::string SummaryItem(std::string_view term, const std::string& text) {
  return "<dt>" + Escape(term) + "</dt><dd>" + Escape(text) + "</dd>\n";
}

std::string Summary(const json& data) {
  const json& served = Field(data, "served");
  const json& interval = Field(data, "interval");
  std::string out = "<h1>Calibration report: camera " +
                    Escape(Plain(Field(data, "camera_id"))) + ", model version " +
                    Escape(Plain(Field(data, "version"))) + "</h1>\n";
  out += "<p class=\"verdict\">" + Escape(Plain(Field(data, "verdict"))) + "</p>\n";
  out += "<dl class=\"summary\">\n";
  out += SummaryItem("trained", UtcTime(Field(data, "trained_at_unix")) + " by " +
                                    Plain(Field(data, "server_build")));
  out += SummaryItem("samples", Plain(Field(data, "sample_count")) + " from run(s) " +
                                    Plain(Field(data, "run_ids")));
  out += SummaryItem("served method", Plain(Field(served, "method")));
  out += SummaryItem("served features", Plain(Field(served, "features")));
  out += SummaryItem("served boundaries (lux)", Plain(Field(served, "boundaries_lux")));
  out +=
      SummaryItem("fixed boundaries (lux)", Plain(Field(data, "fixed_boundaries_lux")));
  const json& lateral = Field(data, "lateral");
  if (lateral.is_object()) {
    for (const auto& [axis, note] : lateral.items()) {
      out += SummaryItem("lateral " + axis, Plain(note));
    }
  }
  out += SummaryItem(
      "interval", Percent(Field(interval, "confidence")) + " nominal, width following " +
                      Plain(Field(interval, "scale")) + "; measured coverage " +
                      Percent(Field(interval, "coverage")) + " on " +
                      Plain(Field(interval, "holdout_samples")) + " held-out samples");
  out += "</dl>\n";
  return out;
}

std::string FiguresTable(const json& figures) {
  std::string out =
      "<h2>Figures</h2>\n"
      "<p class=\"note\">Mean and root-mean-square |z error| in mm. Held-out: each rail "
      "stop predicted by a model trained without it. Nested: held-out, with the choice "
      "of model repeated inside every fold.</p>\n"
      "<table id=\"figures-table\">\n<thead><tr><th>model</th><th>samples</th>"
      "<th>MAE mm</th><th>RMSE mm</th><th>R&sup2;</th><th>held-out MAE mm</th>"
      "<th>nested MAE mm</th></tr></thead>\n<tbody>\n";
  if (figures.is_array()) {
    for (const json& row : figures) {
      const json& model = Field(row, "model");
      out += "<tr data-model=\"" + Escape(Plain(model)) + "\">" + TextCell(model) +
             NumberCell(row, "samples", 0) + NumberCell(row, "mae_mm", 3) +
             NumberCell(row, "rmse_mm", 3) + NumberCell(row, "r2", 4) +
             NumberCell(row, "holdout_mae_mm", 3) + NumberCell(row, "nested_mae_mm", 3) +
             "</tr>\n";
    }
  }
  return out + "</tbody>\n</table>\n";
}

std::string CandidatesTable(const json& candidates) {
  std::string out =
      "<h2>Candidates</h2>\n"
      "<table id=\"candidates-table\">\n<thead><tr><th>method</th>"
      "<th class=\"text\">boundaries lux</th><th class=\"text\">features</th>"
      "<th>MAE mm</th><th>held-out MAE mm</th><th>nested MAE mm</th>"
      "<th class=\"text\">stops judged</th><th class=\"text\">served</th></tr></thead>\n"
      "<tbody>\n";
  if (candidates.is_array()) {
    for (const json& row : candidates) {
      bool served = Field(row, "served") == true;
      out += served ? "<tr class=\"served\" data-served=\"true\">" : "<tr>";
      out += TextCell(Field(row, "method")) + TextCell(Field(row, "boundaries_lux")) +
             TextCell(Field(row, "features")) + NumberCell(row, "mae_mm", 3) +
             NumberCell(row, "holdout_mae_mm", 3) + NumberCell(row, "nested_mae_mm", 3) +
             TextCell(Field(row, "stops")) + "<td class=\"text\">" +
             (served ? "served" : "") + "</td></tr>\n";
    }
  }
  return out + "</tbody>\n</table>\n";
}

// Every method as a whole procedure, the stops it was judged on and why it was not
// compared.
std::string MethodsTable(const json& methods) {
  std::string out =
      "<h2>Methods</h2>\n"
      "<table id=\"methods-table\">\n<thead><tr><th>method</th><th>nested MAE mm</th>"
      "<th class=\"text\">stops judged</th><th class=\"text\">not compared because</th>"
      "</tr></thead>\n<tbody>\n";
  if (methods.is_array()) {
    for (const json& row : methods) {
      out += "<tr>" + TextCell(Field(row, "method")) +
             NumberCell(row, "nested_mae_mm", 3) + TextCell(Field(row, "stops")) +
             "<td class=\"text\">" + Escape(Plain(Field(row, "not_compared"))) +
             "</td></tr>\n";
    }
  }
  return out + "</tbody>\n</table>\n";
}

// Every interval scale judged: coverage and mean half-width overall and by depth third.
std::string ScalesTable(const json& interval) {
  std::string out =
      "<h2>Interval scales</h2>\n"
      "<p class=\"note\">Each stop judged by the scale and quantile calibrated without "
      "it. Valid: coverage at least " +
      Percent(Field(interval, "required_coverage")) +
      " overall and within noise in every depth third; the valid scale of the lowest "
      "interval score serves.</p>\n"
      "<table id=\"scales-table\">\n<thead><tr><th>scale</th><th>coverage</th>"
      "<th>mean half-width mm</th><th>near</th><th>middle</th><th>far</th>"
      "<th>interval score mm</th><th>valid</th><th>serves</th></tr></thead>\n<tbody>\n";
  const json& scales = Field(interval, "scale_candidates");
  if (!scales.is_array()) return out + "</tbody>\n</table>\n";
  for (const json& row : scales) {
    bool chosen = Field(row, "chosen") == true;
    out += chosen ? "<tr class=\"served\">" : "<tr>";
    out += TextCell(Field(row, "kind")) + "<td>" + Percent(Field(row, "coverage")) +
           "</td>" + NumberCell(row, "mean_half_width_mm", 2);
    const json& thirds = Field(row, "coverage_by_depth");
    for (size_t k = 0; k < 3; ++k) {
      const json& g = thirds.is_array() && k < thirds.size() ? thirds[k] : json();
      out += "<td>" + Percent(Field(g, "coverage")) + " \u00b1" +
             Fixed(Field(g, "mean_half_width_mm"), 1) + "</td>";
    }
    out += NumberCell(row, "mean_interval_score_mm", 2) + "<td>" +
           (Field(row, "valid") == true ? "yes" : "no") + "</td><td>" +
           (chosen ? "serves" : "") + "</td></tr>\n";
  }
  return out + "</tbody>\n</table>\n";
}

// The camera's extrinsics (robot_T_camera) and, fitted from pairs, each pair's residual.
std::string ExtrinsicsSection(const json& e) {
  std::string out = "<h2>Extrinsics (robot_T_camera)</h2>\n";
  if (!e.is_object())
    return out +
           "<p class=\"note\" id=\"extrinsics-none\">None: answers are in the camera's "
           "frame only. <code>luxposectl camera extrinsics CAMERA --pairs "
           "FILE.csv</code> "
           "fits them from point pairs.</p>\n";
  out += "<dl class=\"summary\" id=\"extrinsics\">\n";
  out += SummaryItem("rotation", Fixed(Field(e, "angle_deg"), 4) + "\u00b0 about " +
                                     Plain(Field(e, "axis")));
  out += SummaryItem("translation (mm)", Plain(Field(e, "translation_mm")));
  out += SummaryItem("scale", Plain(Field(e, "scale")));
  out += SummaryItem("set", "from " + Plain(Field(e, "source")) + " by " +
                                Plain(Field(e, "set_by")) + ", " +
                                UtcTime(Field(e, "set_at_unix")));
  if (Field(e, "source") == "pairs")
    out +=
        SummaryItem("fit", Plain(Field(e, "pairs")) + " pairs, RMS " +
                               Fixed(Field(e, "rms_mm"), 3) + " mm, largest residual " +
                               Fixed(Field(e, "max_residual_mm"), 3) + " mm");
  out += "</dl>\n";
  const json& residuals = Field(e, "residuals_mm");
  if (!residuals.is_array() || residuals.empty()) return out;
  out +=
      "<table id=\"extrinsics-residuals\">\n<thead><tr><th>pair</th>"
      "<th>residual mm</th></tr></thead>\n<tbody>\n";
  for (size_t i = 0; i < residuals.size(); ++i) {
    const json row = {{"residual_mm", residuals[i]}};
    out += "<tr><td>" + std::to_string(i + 1) + "</td>" +
           NumberCell(row, "residual_mm", 3) + "</tr>\n";
  }
  return out + "</tbody>\n</table>\n";
}

// The data as JSON that can sit inside a <script> element: '<', '>' and '&' only occur
// inside JSON strings, where their \u escapes mean the same, so "</script" and "<!--"
// cannot appear.
std::string ScriptSafeJson(const json& data) {
  std::string out;
  for (char c : Dump(data)) {
    switch (c) {
      case '<':
        out += "\\u003c";
        break;
      case '>':
        out += "\\u003e";
        break;
      case '&':
        out += "\\u0026";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The template with each {{name}} of `values` replaced; the values are not scanned.
std::string Fill(std::string_view page,
                 const std::map<std::string_view, std::string>& values) {
  std::string out;
  out.reserve(page.size() + report_assets::kChartJs.size() + 64 * 1024);
  size_t pos = 0;
  while (true) {
    size_t open = page.find("{{", pos);
    size_t close = open == std::string_view::npos ? open : page.find("}}", open + 2);
    if (close == std::string_view::npos) break;
    auto value = values.find(page.substr(open + 2, close - open - 2));
    if (value == values.end()) {
      out += page.substr(pos, open + 2 - pos);
      pos = open + 2;
      continue;
    }
    out += page.substr(pos, open - pos);
    out += value->second;
    pos = close + 2;
  }
  out += page.substr(pos);
  return out;
}

}  // namespace

std::string RenderReportHtml(const json& data) {
  std::string title = "luxpose calibration report: " + Plain(Field(data, "camera_id")) +
                      " v" + Plain(Field(data, "version"));
  return Fill(report_assets::kTemplate,
              {{"title", Escape(title)},
               {"summary", Summary(data)},
               {"tables", FiguresTable(Field(data, "figures")) +
                              CandidatesTable(Field(data, "candidates")) +
                              MethodsTable(Field(data, "methods")) +
                              ScalesTable(Field(data, "interval")) +
                              ExtrinsicsSection(Field(data, "extrinsics"))},
               {"data", ScriptSafeJson(data)},
               {"chart_js", std::string(report_assets::kChartJs)}});
}

}  // namespace luxpose
