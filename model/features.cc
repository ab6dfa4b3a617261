#include "model/features.h"

#include <sstream>

#include "common/text.h"

namespace luxpose {

Result<FeatureSet> FeatureSet::FromNames(const std::vector<std::string>& names) {
  constexpr const char* kAccepted =
      "; a feature set names z and any of x, y, lux, z2 and lux_z, each once";
  FeatureSet f;
  f.mask_ = 0;
  for (const std::string& name : names) {
    int j = 0;
    while (j < kFeatureCount && name != kAllFeatureNames[j]) ++j;
    if (j == kFeatureCount || f.Uses(j)) {
      return InvalidArgument("feature " + Quoted(name) + " is " +
                             (j == kFeatureCount ? "unknown" : "repeated") + kAccepted);
    }
    f.mask_ |= 1u << j;
  }
  if (!f.Uses(kZFeature))
    return InvalidArgument(std::string("feature set lacks 'z'") + kAccepted);
  return f;
}

Result<FeatureSet> FeatureSet::Parse(const std::string& text) {
  std::vector<std::string> names;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) names.push_back(item);
  return FromNames(names);
}

std::vector<std::string> FeatureSet::Names() const {
  std::vector<std::string> names;
  for (int j = 0; j < kFeatureCount; ++j)
    if (Uses(j)) names.push_back(kAllFeatureNames[j]);
  return names;
}

std::string FeatureSet::ToString() const {
  std::string s;
  for (const std::string& n : Names()) s += (s.empty() ? "" : ",") + n;
  return s;
}

}  // namespace luxpose
