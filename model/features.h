// Features: the regressors a correction may use, computed from one measurement.
//
// The published method regresses on the measured x, y, z and lux. Two more are offered:
// z² (the tracker's depth error grows roughly with the square of the distance) and
// lux·z (the light's effect grows with the distance). A feature set is the published
// four plus any of the two. Plain values; safe to share between threads.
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

// Which features a fit uses: the published four always, z² and lux·z when set.
class FeatureSet {
 public:
  FeatureSet() = default;  // the published four
  FeatureSet(bool z2, bool lux_z) : z2_(z2), lux_z_(lux_z) {}

  // Every set, fewest features first: the order the parsimony rule walks.
  static std::vector<FeatureSet> All() {
    return {FeatureSet(false, false), FeatureSet(true, false), FeatureSet(false, true),
            FeatureSet(true, true)};
  }
  // "x,y,z,lux,z2": names joined by commas, in coefficient order. INVALID_ARGUMENT
  // unless the names are the published four plus any of z2 and lux_z.
  static Result<FeatureSet> Parse(const std::string& text);
  static Result<FeatureSet> FromNames(const std::vector<std::string>& names);

  bool Uses(int feature) const {
    return feature < kLinearFeatureCount || (feature == 4 && z2_) ||
           (feature == 5 && lux_z_);
  }
  int size() const { return kLinearFeatureCount + z2_ + lux_z_; }
  std::vector<std::string> Names() const;
  std::string ToString() const;

  bool operator==(const FeatureSet& o) const {
    return z2_ == o.z2_ && lux_z_ == o.lux_z_;
  }
  bool operator!=(const FeatureSet& o) const { return !(*this == o); }

 private:
  bool z2_ = false;
  bool lux_z_ = false;
};

}  // namespace luxpose
