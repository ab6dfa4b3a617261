#include "server/grpc/frame_stream_filter.h"

#include <string>

namespace luxpose::server {

void FrameStreamFilter::Apply(const v1::FramePredictRequest& req,
                              v1::FramePredictResponse* resp) {
  if (resp->error_code() != 0) return;  // no observation: the filters wait
  if (req.has_filter()) params_ = req.filter();
  if (!params_) return;
  const int64_t ts = req.timestamp_us();
  if (ts != 0 && last_us_ != 0 && ts <= last_us_) {
    Fail(InvalidArgument("timestamp_us " + std::to_string(ts) +
                         " is not after the previous frame's, " +
                         std::to_string(last_us_) + "; timestamps must increase"),
         resp);
    return;
  }
  if (ts != 0) last_us_ = ts;
  std::map<int32_t, StreamFilter> kept;
  for (v1::MarkerPrediction& m : *resp->mutable_markers()) {
    const int32_t id = m.detection().id();
    auto it = filters_.find(id);
    StreamFilter f = it != filters_.end() ? it->second : StreamFilter();
    if (Status s = f.Apply(&*params_, ts, false, m.mutable_prediction()); !s.ok()) {
      Fail(s, resp);
      return;
    }
    kept[id] = f;
  }
  filters_ = std::move(kept);
}

void FrameStreamFilter::Fail(const Status& s, v1::FramePredictResponse* resp) {
  const int64_t sequence = resp->sequence();
  resp->Clear();
  resp->set_error_code(static_cast<int32_t>(s.code()));
  resp->set_error_message(s.message());
  resp->set_error_reason(s.reason());
  resp->set_sequence(sequence);
}

}  // namespace luxpose::server
