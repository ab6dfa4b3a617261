// The One Euro filter (Casiez, Roussel and Vogel, CHI 2012): a first-order low-pass
// filter whose cutoff rises with the signal's speed, so that a still marker is
// smoothed hard (little jitter) and a moving one follows closely (little lag).
//
//   speed  dx = (x - x_prev) / dt, smoothed with cutoff d_cutoff
//   cutoff fc = min_cutoff + beta * |dx|
//   output x_hat = x_hat_prev + alpha(fc, dt) * (x - x_hat_prev),
//          alpha = 1 / (1 + tau / dt), tau = 1 / (2 pi fc)
//
// A plain value; not thread-safe (one per stream).
#pragma once

#include <cstdint>

namespace luxpose {

struct OneEuroParams {
  double min_cutoff_hz = 1.0;  // cutoff at rest: lower, smoother
  double beta = 0.0;           // cutoff increase per unit/s of speed: higher, less lag
  double d_cutoff_hz = 1.0;    // cutoff of the speed estimate
};

// A stream's filter as a client asks for it: 0 for a default (1 Hz cutoffs, a gap of
// 500 ms restarts it).
struct OneEuroSettings {
  double min_cutoff_hz = 0;
  double beta = 0;
  double d_cutoff_hz = 0;
  int64_t reset_after_ms = 0;
};

class OneEuroFilter {
 public:
  explicit OneEuroFilter(OneEuroParams params = {}) : params_(params) {}

  // The filtered value of `x`, taken `dt_s` (> 0) after the previous one. The first
  // value after construction or Reset passes through unchanged.
  double Filter(double x, double dt_s);
  void Reset() { started_ = false; }
  void set_params(const OneEuroParams& p) { params_ = p; }

 private:
  static double Alpha(double cutoff_hz, double dt_s);

  OneEuroParams params_;
  bool started_ = false;
  double x_prev_ = 0;
  double dx_prev_ = 0;
};

}  // namespace luxpose
