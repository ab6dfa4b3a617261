// LightRanges (model/light_ranges.h): boundaries validated, ranges looked up, parsed.
#include "model/light_ranges.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace luxpose {
namespace {

TEST(LightRanges, ValidatesBoundaries) {
  EXPECT_FALSE(LightRanges::Make({200, 100}).ok());
  EXPECT_FALSE(LightRanges::Make({0}).ok());
  EXPECT_FALSE(LightRanges::Make({std::nan("")}).ok());
  auto r = LightRanges::Make({165, 200});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->RangeOf(164.9), 0);
  EXPECT_EQ(r->RangeOf(165), 1);
  EXPECT_EQ(r->RangeOf(200), 2);
  EXPECT_EQ(FormatBoundaries(r->boundaries()), "165,200");
  EXPECT_EQ(*ParseBoundaries("165,200"), (std::vector<double>{165, 200}));
  EXPECT_FALSE(ParseBoundaries("165,abc").ok());
}

}  // namespace
}  // namespace luxpose
