#include "model/one_euro.h"

#include <cmath>

namespace luxpose {

double OneEuroFilter::Alpha(double cutoff_hz, double dt_s) {
  const double tau = 1.0 / (2.0 * M_PI * cutoff_hz);
  return 1.0 / (1.0 + tau / dt_s);
}

double OneEuroFilter::Filter(double x, double dt_s) {
  if (!started_) {
    started_ = true;
    x_prev_ = x;
    dx_prev_ = 0;
    return x;
  }
  const double dx = (x - x_prev_) / dt_s;
  const double a_d = Alpha(params_.d_cutoff_hz, dt_s);
  dx_prev_ += a_d * (dx - dx_prev_);
  const double cutoff = params_.min_cutoff_hz + params_.beta * std::abs(dx_prev_);
  x_prev_ += Alpha(cutoff, dt_s) * (x - x_prev_);
  return x_prev_;
}

}  // namespace luxpose
