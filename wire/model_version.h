// Wire forms of model versions and what belongs to them (luxpose.v1 ModelVersion, Fit,
// Figures, IntervalCalibration, ReportSample), both ways. Pure functions; safe from any
// thread.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "common/status.h"
#include "luxpose/v1/model_report.pb.h"
#include "luxpose/v1/model_version.pb.h"
#include "model/model_version.h"
#include "model/sample.h"
#include "model/trainer.h"
#include "wire/interval.h"  // IntervalCalibration both ways

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

// `aliases`: the camera's aliases; those pointing at `m` are listed in the message.
void ToProto(const ModelVersion& m, const std::map<std::string, int64_t>& aliases,
             v1::ModelVersion* p);
// A version as a client sent it (ImportModel). INVALID_ARGUMENT for bad boundaries, an
// unknown method or feature, or stored residuals out of order or too many.
Result<ModelVersion> FromProto(const v1::ModelVersion& p);
// Sample `i` of a calibration report: what the training predicted for it, with the
// served interval at `confidence` of calibration `cal` around its held-out z.
void ToProto(const Sample& s, const TrainingTrace& t, size_t i,
             const IntervalCalibration& cal, double confidence, v1::ReportSample* p);

}  // namespace luxpose::wire
