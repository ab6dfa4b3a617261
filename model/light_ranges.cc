#include "model/light_ranges.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

#include "common/text.h"

namespace luxpose {

Result<LightRanges> LightRanges::Make(std::vector<double> boundaries) {
  if (boundaries.size() > kMaxBoundaries) {
    return InvalidArgument("light ranges: " + std::to_string(boundaries.size()) +
                           " boundaries given; accepted: at most " +
                           std::to_string(kMaxBoundaries));
  }
  for (size_t i = 0; i < boundaries.size(); ++i) {
    double b = boundaries[i];
    if (!std::isfinite(b) || b <= 0) {
      return InvalidArgument("light range boundary " + ShowNumber(b, 17) +
                             " is not a finite lux value > 0");
    }
    if (i > 0 && b <= boundaries[i - 1]) {
      return InvalidArgument(
          "light range boundaries must be strictly ascending: " + ShowNumber(b, 17) +
          " follows " + ShowNumber(boundaries[i - 1], 17));
    }
  }
  return LightRanges(std::move(boundaries));
}

int LightRanges::RangeOf(double lux) const {
  int r = 0;
  while (r < static_cast<int>(boundaries_.size()) && lux >= boundaries_[r]) ++r;
  return r;
}

double LightRanges::lo(int range) const {
  return range == 0 ? 0.0 : boundaries_[range - 1];
}

double LightRanges::hi(int range) const {
  return range == static_cast<int>(boundaries_.size())
             ? std::numeric_limits<double>::infinity()
             : boundaries_[range];
}

std::string LightRanges::Describe(int range) const {
  std::string hi_text = std::isinf(hi(range)) ? "inf" : ShowNumber(hi(range), 17);
  return std::to_string(range) + " [" + ShowNumber(lo(range), 17) + ", " + hi_text +
         ") lux";
}

std::string FormatBoundaries(const std::vector<double>& boundaries) {
  return JoinNumbers(boundaries);
}

Result<std::vector<double>> ParseBoundaries(const std::string& text) {
  std::vector<double> out;
  if (text.empty()) return out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    double v = 0;
    const char* end = item.data() + item.size();
    auto [ptr, ec] = std::from_chars(item.data(), end, v);
    if (ec != std::errc() || ptr != end) {
      return InvalidArgument("light range boundary " + Quoted(item) +
                             " is not a number; accepted: ascending lux values such as "
                             "100,200");
    }
    out.push_back(v);
  }
  if (!text.empty() && text.back() == ',') {
    return InvalidArgument("light range boundaries " + Quoted(text) +
                           " end with a comma");
  }
  return out;
}

}  // namespace luxpose
