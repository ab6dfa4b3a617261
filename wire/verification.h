// Wire forms of verifications, drift and comparisons (luxpose.v1 VerifyRequest,
// VerifyResponse, VersionDrift, CompareResponse). Pure functions; safe from any thread.
#pragma once

#include <optional>
#include <vector>

#include "luxpose/v1/model_report.pb.h"
#include "luxpose/v1/monitoring.pb.h"
#include "model/correction.h"
#include "model/paired_comparison.h"
#include "model/verification.h"

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

// The verification asked for, without answers (measured_at_us 0: now).
Verification FromProto(const v1::VerifyRequest& req);
// A stored verification with the correction of each answer that was not refused.
void ToProto(const Verification& v, const std::vector<std::optional<Correction>>& c,
             v1::VerifyResponse* p);
void ToProto(const VersionDrift& d, v1::VersionDrift* p);
// The verification's answers as the report's history: one per version.
void ToProto(const Verification& v,
             google::protobuf::RepeatedPtrField<v1::ReportVerification>* out);
// The comparison's figures; the sides' aliases and promises are the caller's.
void ToProto(const PairedComparison& c, v1::CompareResponse* p);

}  // namespace luxpose::wire
