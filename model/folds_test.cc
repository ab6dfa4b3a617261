#include "model/folds.h"

#include <gtest/gtest.h>

#include <cmath>

namespace luxpose {
namespace {

Sample At(double x, double y, double z, int32_t stop) {
  Sample s;
  s.true_x_mm = x;
  s.true_y_mm = y;
  s.true_z_mm = z;
  s.measured = {x, y, z + 10, 150};
  s.stop = stop;
  return s;
}

// Two runs along the same rail line share their positions: one fold per position.
// A third run elsewhere has stops 0, 1 too, but at other positions: folds of its own.
TEST(FoldsTest, AFoldIsOneTruePositionAcrossRuns) {
  std::vector<Sample> samples = {At(0, 0, 300, 0),  At(0, 0, 400, 1),
                                 At(0, 0, 300, 0),  At(0, 0, 400.4, 1),
                                 At(60, 0, 300, 0), At(60, 0, 400, 1)};
  FoldAssignment f = AssignFolds(samples, 200, 20000, 10);
  EXPECT_EQ(f.folds, 4);
  EXPECT_EQ(f.scheme, "leave-one-stop-out");
  EXPECT_EQ(f.fold[0], f.fold[2]);
  EXPECT_EQ(f.fold[1], f.fold[3]);  // within the 1 mm grid
  EXPECT_NE(f.fold[0], f.fold[4]);  // stop 0 of another line
  EXPECT_NE(f.fold[1], f.fold[5]);
  EXPECT_NE(f.fold[4], f.fold[5]);
}

TEST(FoldsTest, ManyPositionsGoToKFoldsKeepingEachWhole) {
  std::vector<Sample> samples;
  for (int run = 0; run < 2; ++run)
    for (int k = 0; k < 30; ++k) samples.push_back(At(0, 0, 300 + 10 * k, k));
  FoldAssignment f = AssignFolds(samples, 20, 20000, 10);
  EXPECT_EQ(f.folds, 10);
  EXPECT_EQ(f.scheme, "k-fold by stop");
  for (int k = 0; k < 30; ++k) EXPECT_EQ(f.fold[k], f.fold[30 + k]);
}

TEST(FoldsTest, CountsThePositionsPredicted) {
  std::vector<Sample> samples = {At(0, 0, 300, 0), At(0, 0, 300, 0), At(0, 0, 400, 1),
                                 At(0, 0, 500, 2)};
  const double nan = std::nan("");
  const PositionGroups positions = GroupByPosition(samples);
  EXPECT_EQ(StopsPredicted(positions, {1, nan, nan, 2}), 2u);
  EXPECT_EQ(StopsPredicted(positions, {nan, 1, 1, 1}), 3u);
  EXPECT_TRUE(HoldsSeveralPositions(samples));
  EXPECT_FALSE(HoldsSeveralPositions({At(0, 0, 300, 0), At(0, 0, 300.2, 1)}));
}

}  // namespace
}  // namespace luxpose
