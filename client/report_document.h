// The calibration report's document: a version's figures, candidates and training
// samples (from GetReport) in the form RenderReportHtml draws.
//
// Pure function; safe to call from any thread.
#pragma once

#include <nlohmann/json.hpp>

#include "luxpose/v1/model_report.pb.h"

namespace luxpose {

// Figures rows: the raw tracker, the published simple regression, the per-range model
// with the fixed boundaries (when the version has that candidate) and the served one,
// each in-sample, held out by stop and nested. NaN predictions become null.
nlohmann::json ReportDocument(const v1::ReportResponse& report);

}  // namespace luxpose
