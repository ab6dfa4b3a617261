// FrameStreamFilter: the filters of one PredictFrameStream, one StreamFilter per
// tracked marker id, fed the frames' answers in order. A marker missing from a frame
// that succeeded was lost: its filter starts again when it is found.
//
// One per stream; not thread-safe (the stream writes its answers in order).
#pragma once

#include <cstdint>
#include <map>
#include <optional>

#include "common/status.h"
#include "luxpose/v1/luxpose.grpc.pb.h"
#include "server/grpc/stream_filter.h"

namespace luxpose::server {

class FrameStreamFilter {
 public:
  // Smooths `resp`, the answer to `req`; on a bad timestamp, turns it into that error.
  void Apply(const v1::FramePredictRequest& req, v1::FramePredictResponse* resp);

  // Turns `resp` into the error `s`, keeping its sequence number.
  static void Fail(const Status& s, v1::FramePredictResponse* resp);

 private:
  std::optional<v1::OneEuroFilter> params_;
  int64_t last_us_ = 0;
  std::map<int32_t, StreamFilter> filters_;
};

}  // namespace luxpose::server
