// StreamSmoother and FrameSmoother: the One Euro smoothing of a stream's answers, as the
// domain's last step in assembling them. A StreamSmoother smooths one PredictStream's
// corrected x, y and z; a FrameSmoother keeps one StreamSmoother per tracked marker of
// a PredictFrameStream, restarted when its marker is lost. The robot frame is mapped
// from the smoothed answer (the wire reads it from the outcome).
//
// One per stream; not thread-safe (a stream answers in order).
#pragma once

#include <cstdint>
#include <map>
#include <optional>

#include "answers/answers.h"
#include "common/status.h"
#include "model/one_euro.h"

namespace luxpose::server {

using SmoothingParams = OneEuroSettings;  // model/one_euro.h

class StreamSmoother {
 public:
  // Configures the filter from a request that carries parameters (null: none; a later
  // request may change them), then smooths `answer` when a filter is configured: z (and
  // x, y) become the filtered values, unfiltered_z_mm keeps the correction, and the
  // interval moves with z. `reset`, or a gap longer than reset_after_ms, starts the
  // filter again from this answer. INVALID_ARGUMENT for parameters out of range or a
  // timestamp that does not increase; nothing is changed then.
  Status Apply(const SmoothingParams* params, int64_t timestamp_us, bool reset,
               PredictOutcome& answer);
  // Checks parameters without applying them.
  static Status Check(const SmoothingParams& params);

  static constexpr double kDefaultFrameS = 1.0 / 30;
  static constexpr int64_t kDefaultResetAfterMs = 500;

 private:
  bool active_ = false;
  int64_t reset_after_us_ = kDefaultResetAfterMs * 1000;
  int64_t last_us_ = 0;  // 0: no timestamp seen yet
  OneEuroFilter x_, y_, z_;
};

class FrameSmoother {
 public:
  // Smooths every marker of `frame` (the frame's parameters when it carries them);
  // INVALID_ARGUMENT for a timestamp that does not increase.
  Status Apply(const SmoothingParams* params, int64_t timestamp_us,
               FramePrediction& frame);

 private:
  std::optional<SmoothingParams> params_;
  int64_t last_us_ = 0;
  std::map<int, StreamSmoother> markers_;
};

}  // namespace luxpose::server
