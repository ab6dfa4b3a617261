// The wire forms of samples and measurements, as domain values. Depends on the
// generated messages and the model only, so the fuzz harnesses can use it too.
#pragma once

#include "luxpose/v1/luxpose.pb.h"
#include "model/sample.h"

namespace luxpose::server {

Sample FromProto(const v1::Sample& p);
Measurement FromProto(const v1::Measurement& p);

}  // namespace luxpose::server
