#include "vision/settle.h"

#include <algorithm>
#include <cmath>

#include "model/median.h"

namespace luxpose::vision {
namespace {

constexpr double kSigmas = 4;
constexpr double kRelativeFloor = 0.002;
constexpr double kFloorMm = 0.5;
constexpr double kMaxOutlierShare = 0.25;

}  // namespace

SettledFrames FindSettledFrames(const std::vector<double>& z_mm) {
  SettledFrames out;
  out.used.assign(z_mm.size(), false);
  std::vector<double> found;
  for (double z : z_mm) {
    if (!std::isnan(z)) found.push_back(z);
  }
  if (found.size() < 3) {
    for (size_t i = 0; i < z_mm.size(); ++i) out.used[i] = !std::isnan(z_mm[i]);
    return out;
  }
  std::vector<double> tail(found.end() - (found.size() + 1) / 2, found.end());
  double median = Median(tail);
  double sigma = 1.4826 * MedianAbsoluteDeviation(tail, median);
  double tolerance =
      std::max({kSigmas * sigma, kRelativeFloor * std::abs(median), kFloorMm});
  auto agrees = [&](double z) { return std::abs(z - median) <= tolerance; };

  // From each frame on: how many frames were found, and how many of those disagree.
  int n = static_cast<int>(z_mm.size());
  std::vector<int> found_from(n + 1, 0), disagree_from(n + 1, 0);
  for (int i = n - 1; i >= 0; --i) {
    bool hit = !std::isnan(z_mm[i]);
    found_from[i] = found_from[i + 1] + hit;
    disagree_from[i] = disagree_from[i + 1] + (hit && !agrees(z_mm[i]));
  }
  out.first = n;
  for (int i = 0; i < n; ++i) {
    if (std::isnan(z_mm[i]) || !agrees(z_mm[i])) continue;
    if (disagree_from[i] <= kMaxOutlierShare * found_from[i]) {
      out.first = i;
      break;
    }
  }
  for (int i = out.first; i < n; ++i) {
    if (std::isnan(z_mm[i])) continue;
    out.used[i] = agrees(z_mm[i]);
    out.outliers += !out.used[i];
  }
  return out;
}

}  // namespace luxpose::vision
