// Features: the regressors a correction may use, computed from one measurement.
//
// The published method regresses on the measured x, y, z and lux. Two more are offered:
// z² (the tracker's depth error grows roughly with the square of the distance) and
// lux·z (the light's effect grows with the distance). A feature set is the published
// four plus any of the two, less those the runs did not move. Plain values; safe to
// share between threads.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "model/sample.h"

namespace luxpose {

// Every feature, in coefficient order.
inline constexpr int kFeatureCount = 6;
inline constexpr std::array<const char*, kFeatureCount> kAllFeatureNames = {
    "x", "y", "z", "lux", "z2", "lux_z"};
// The published features: the first four.
inline constexpr int kLinearFeatureCount = 4;

inline std::array<double, kFeatureCount> FeatureValues(const Measurement& m) {
  return {m.x_mm, m.y_mm, m.z_mm, m.lux, m.z_mm * m.z_mm, m.lux * m.z_mm};
}

// Which features a fit uses: by default the published four, plus z² and lux·z when set;
// any of x, y and lux may be left out (where the runs did not move them, see
// model/identifiability.h). z is always in.
class FeatureSet {
 public:
  FeatureSet() = default;  // the published four
  FeatureSet(bool z2, bool lux_z) : mask_(kPublished | (z2 << 4) | (lux_z << 5)) {}

  // Every set of the published four plus any of z² and lux·z, fewest features first:
  // the order the parsimony rule walks.
  static std::vector<FeatureSet> All() {
    return {FeatureSet(false, false), FeatureSet(true, false), FeatureSet(false, true),
            FeatureSet(true, true)};
  }
  // "x,y,z,lux,z2": names joined by commas, in coefficient order. INVALID_ARGUMENT
  // unless they name distinct features and include z.
  static Result<FeatureSet> Parse(const std::string& text);
  static Result<FeatureSet> FromNames(const std::vector<std::string>& names);

  bool Uses(int feature) const { return (mask_ >> feature) & 1u; }
  // The same set without `feature` (z stays: it cannot be left out).
  FeatureSet Without(int feature) const {
    FeatureSet f = *this;
    if (feature != kZFeature) f.mask_ &= ~(1u << feature);
    return f;
  }
  int size() const { return __builtin_popcount(mask_); }
  std::vector<std::string> Names() const;
  std::string ToString() const;

  bool operator==(const FeatureSet& o) const { return mask_ == o.mask_; }
  bool operator!=(const FeatureSet& o) const { return !(*this == o); }

  static constexpr int kXFeature = 0, kYFeature = 1, kZFeature = 2, kLuxFeature = 3;

 private:
  static constexpr unsigned kPublished = 0b1111;
  unsigned mask_ = kPublished;
};

}  // namespace luxpose
