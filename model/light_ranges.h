// Light ranges: the lux intervals within which a camera's tracker errs alike.
//
// Interior boundaries b_1 < ... < b_n split lux into n + 1 ranges: [0, b_1), [b_1, b_2),
// ..., [b_n, +inf). An immutable value; safe to share between threads.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"

namespace luxpose {

class LightRanges {
 public:
  // One range for all lux.
  LightRanges() = default;
  // The published default: 40-99, 100-199 and 200-310 lux.
  static LightRanges Default() { return LightRanges({100, 200}); }
  // INVALID_ARGUMENT unless every boundary is finite, > 0 and strictly ascending, with
  // at most kMaxBoundaries of them.
  static Result<LightRanges> Make(std::vector<double> boundaries);

  static constexpr size_t kMaxBoundaries = 15;

  size_t count() const { return boundaries_.size() + 1; }
  const std::vector<double>& boundaries() const { return boundaries_; }
  // The range a lux value falls into.
  int RangeOf(double lux) const;
  double lo(int range) const;
  double hi(int range) const;
  // "1 [165, 200) lux": numbered from 0, as Prediction.range
  std::string Describe(int range) const;

 private:
  explicit LightRanges(std::vector<double> b) : boundaries_(std::move(b)) {}
  std::vector<double> boundaries_;
};

// "165,200" (empty for one range); the inverse of ParseBoundaries.
std::string FormatBoundaries(const std::vector<double>& boundaries);
// Parses "165,200" (an empty string: no boundaries). INVALID_ARGUMENT naming the bad
// item.
Result<std::vector<double>> ParseBoundaries(const std::string& text);

}  // namespace luxpose
