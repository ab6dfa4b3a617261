// The calibration report: one self-contained HTML page about a camera's model version.
//
// The page carries Chart.js and the report data inline and loads nothing else (its
// Content-Security-Policy forbids it), so it can be mailed, archived or opened offline.
// It has a header (camera, version, served method and light ranges, lateral notes,
// interval), the figures and candidates tables, and charts drawn in the browser:
//   chart-raw-error        raw z - true z against true z
//   chart-corrected-error  simple and per-range error, in-sample and held-out, by true z
//   chart-residual-lux     served held-out residual by lux, coloured by light range, with
//                          the served boundaries as vertical lines
//   chart-coverage         served held-out residual by true z inside the interval band
//   chart-width-depth      interval half-width and coverage by depth third
//   chart-verifications    live error of every version against time (only when the
//                          camera has verifications; else the section says so)
// After drawing, the page writes {"charts":[{"id","points","x","y","w","h"}...],
// "errors":[...],"page":{"width","height"}} into <pre id="render-status"> (rectangles in
// CSS px of the page), which tests read back from the browser's DOM.
//
// Pure function of its input; safe to call from any thread.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace luxpose {

// The report for `data`, a document of this form (mm and lux; any number may be null,
// any field missing, and the page then shows "n/a" or leaves the point out):
//   camera_id, version, trained_at_unix, server_build, sample_count, run_ids[],
//   served {method, boundaries_lux[], features[]}, fixed_boundaries_lux[],
//   interval {confidence, half_width_mm, coverage, holdout_samples},
//   lateral {x, y} (notes), figures [{model, samples, mae_mm, rmse_mm, r2,
//   holdout_mae_mm, nested_mae_mm}], candidates [{method, boundaries_lux[], features[],
//   mae_mm, holdout_mae_mm, nested_mae_mm, served}], samples [{stop, lux, true_z_mm,
//   raw_z_mm, simple_z_mm, simple_holdout_z_mm, ranged_z_mm, ranged_holdout_z_mm,
//   ranged_range, served_holdout_z_mm, served_range, z_lo_mm, z_hi_mm}],
//   verifications [{at_unix, version, alias, z_error_mm, covered}] (oldest first),
//   extrinsics {angle_deg, axis[], translation_mm[], scale, source, pairs, rms_mm,
//   max_residual_mm, residuals_mm[], set_by, set_at_unix} or null.
// Ranges are numbered from 0 (below the first boundary). Every numeric table cell carries
// data-key (the field) and data-value (the input number exactly as JSON wrote it, empty
// for null); figures rows carry data-model. Never throws (invalid UTF-8 in the embedded
// JSON is replaced).
std::string RenderReportHtml(const nlohmann::json& data);

}  // namespace luxpose
