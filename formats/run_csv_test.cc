// ParseRunCsv (formats/run_csv.h): malformed cells, line endings, column order.
#include "formats/run_csv.h"

#include <gtest/gtest.h>

#include <string>

namespace luxpose {
namespace {

TEST(RunCsv, ReportsLineAndColumnOfAMalformedCell) {
  auto r = ParseRunCsv(
      "lux,true_z_mm,true_x_mm,true_y_mm,measured_x_mm,measured_y_mm,measured_z_mm\n"
      "100,250,0,0,1,2,300\n"
      "100,260,0,0,1,x2,310\n");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "line 3, column 'measured_y_mm': 'x2' is not a number");
  auto missing = ParseRunCsv("lux,true_z_mm\n1,2\n");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("'true_x_mm' is missing"), std::string::npos);
}

TEST(RunCsv, AcceptsWindowsLineEndingsAndByteOrderMark) {
  auto r = ParseRunCsv(
      "\xEF\xBB\xBFtrue_x_mm,true_y_mm,true_z_mm,measured_x_mm,measured_y_mm,measured_z_"
      "mm,"
      "lux\r\n"
      "0,0,250,-13.2,23.5,322.7,250\r\n"
      "\r\n"
      "0,0,260,-13.1,24.1,334.8,232\r\n");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[1].measured.lux, 232);
}

TEST(RunCsv, ColumnsInAnyOrderWithOptionalStop) {
  auto r = ParseRunCsv(
      "stop,lux,true_z_mm,true_x_mm,true_y_mm,measured_x_mm,measured_y_mm,measured_z_mm\n"
      "7,100,250,0,0,1,2,300\n");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ((*r)[0].stop, 7);
  EXPECT_EQ((*r)[0].measured.lux, 100);
  EXPECT_EQ((*r)[0].measured.z_mm, 300);
  EXPECT_EQ((*r)[0].true_z_mm, 250);
}

}  // namespace
}  // namespace luxpose
