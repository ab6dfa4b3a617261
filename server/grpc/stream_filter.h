// The temporal filter of one PredictStream, or of one marker in a PredictFrameStream:
// One Euro filters on the corrected x, y and z of the answers, configured by the
// stream's requests.
//
// One per stream (per marker); not thread-safe (a stream answers in order).
#pragma once

#include <cstdint>

#include "common/status.h"
#include "luxpose/v1/luxpose.grpc.pb.h"
#include "model/one_euro.h"

namespace luxpose::server {

class StreamFilter {
 public:
  // Configures the filter from a request that carries one (a later request may change
  // the parameters), then smooths `answer` in place when a filter is configured:
  // z (and x, y) become the filtered values, unfiltered_z_mm keeps the correction, and
  // the interval moves with z. A reset_filter request, or a gap longer than the
  // filter's reset_after_ms, starts the filter again from the request.
  // INVALID_ARGUMENT for negative or non-finite parameters, or a timestamp that does
  // not increase; nothing is changed then.
  Status Apply(const v1::PredictRequest& req, v1::Prediction* answer) {
    return Apply(req.has_filter() ? &req.filter() : nullptr, req.timestamp_us(),
                 req.reset_filter(), answer);
  }
  // The same with the request's parts: `params` null when the request has none.
  Status Apply(const v1::OneEuroFilter* params, int64_t timestamp_us, bool reset,
               v1::Prediction* answer);
  // Checks a request's filter parameters without applying them.
  static Status Check(const v1::OneEuroFilter& params);

  static constexpr double kDefaultFrameS = 1.0 / 30;
  static constexpr int64_t kDefaultResetAfterMs = 500;

 private:
  bool active_ = false;
  int64_t reset_after_us_ = kDefaultResetAfterMs * 1000;
  int64_t last_us_ = 0;  // 0: no timestamp seen yet
  OneEuroFilter x_, y_, z_;
};

}  // namespace luxpose::server
