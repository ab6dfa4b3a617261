// Cameras on a real SQLite store: registration and its checks, uploads that store whole
// runs or nothing, idempotency keys, and deletion with everything a camera holds.
#include "server/domain/cameras.h"

#include <gtest/gtest.h>

#include "server/domain/test_support.h"

namespace luxpose::server {
namespace {

class CamerasTest : public DomainTest {};

TEST_F(CamerasTest, ARegisteredCameraIsReadAndListedByItsCell) {
  Register("cam-1");
  auto got = cameras_.Get("cam-1");
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->camera.boundaries_lux, (std::vector<double>{165, 200}));
  EXPECT_EQ(got->serving_version, 0);
  auto listed = cameras_.List("cell-1");
  ASSERT_TRUE(listed.ok());
  ASSERT_EQ(listed->size(), 1u);
  EXPECT_EQ(listed->front().camera.id, "cam-1");
  EXPECT_TRUE(cameras_.List("cell-2")->empty());
  EXPECT_EQ(cameras_.CellOf("cam-1"), "cell-1");
}

TEST_F(CamerasTest, ASecondRegistrationOrABadIdChangesNothing) {
  Register("cam-1");
  Camera again;
  again.id = "cam-1";
  again.boundaries_lux = {100};
  EXPECT_EQ(cameras_.Register(again).status().code(), Code::kAlreadyExists);
  EXPECT_EQ(cameras_.Get("cam-1")->camera.boundaries_lux,
            (std::vector<double>{165, 200}));
  Camera bad;
  bad.id = std::string(10'000, 'x') + " no spaces";
  Status s = cameras_.Register(bad).status();
  EXPECT_EQ(s.code(), Code::kInvalidArgument);
  EXPECT_LT(s.message().size(), 300u) << "unbounded input echoed";
  EXPECT_NE(s.message().find("accepted"), std::string::npos) << s.message();
  EXPECT_EQ(cameras_.List("")->size(), 1u);
  EXPECT_EQ(cameras_.Get("nobody").status().code(), Code::kNotFound);
}

TEST_F(CamerasTest, AnUploadStoresTheWholeRunOnlyWhenFinished) {
  Register("cam-1");
  auto upload = cameras_.BeginUpload("cam-1", {"note", "run.csv", ""}, false);
  ASSERT_TRUE(upload.ok()) << upload.status().ToString();
  for (const Sample& s : BundledRun()) ASSERT_TRUE((*upload)->Add(s).ok());
  EXPECT_TRUE(cameras_.ListRuns("cam-1")->empty());
  auto out = (*upload)->Finish();
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->accepted, kBundledRunStops);
  auto runs = cameras_.ListRuns("cam-1");
  ASSERT_EQ(runs->size(), 1u);
  EXPECT_EQ(runs->front().samples, static_cast<int64_t>(kBundledRunStops));
  EXPECT_EQ(runs->front().meta.note, "note");
}

TEST_F(CamerasTest, AnUploadToAnUnknownCameraIsNotFound) {
  EXPECT_EQ(cameras_.BeginUpload("nobody", {}, false).status().code(), Code::kNotFound);
}

TEST_F(CamerasTest, AKeyUsedOnceNamesTheRunItStored) {
  Register("cam-1");
  RunMeta meta;
  meta.idempotency_key = "day-1";
  UploadOutcome first = Upload("cam-1", BundledRun(), meta);
  auto prior = cameras_.PriorUpload("cam-1", "day-1");
  ASSERT_TRUE(prior.ok()) << prior.status().ToString();
  ASSERT_TRUE(prior->has_value());
  EXPECT_TRUE((*prior)->replayed);
  EXPECT_EQ((*prior)->run.id, first.run.id);
  EXPECT_FALSE(cameras_.PriorUpload("cam-1", "day-2")->has_value());
}

TEST_F(CamerasTest, DeletingACameraTakesItsRunsAndVersions) {
  ASSERT_NE(Calibrated("cam-1"), nullptr);
  Upload("cam-1", BundledRun());
  auto deleted = cameras_.Delete("cam-1");
  ASSERT_TRUE(deleted.ok()) << deleted.status().ToString();
  EXPECT_EQ(deleted->runs, 2);
  EXPECT_EQ(deleted->samples, 2 * static_cast<int64_t>(kBundledRunStops));
  EXPECT_EQ(deleted->versions, 1);
  EXPECT_EQ(cameras_.Get("cam-1").status().code(), Code::kNotFound);
  EXPECT_EQ(versions_.Aliased("cam-1", kProductionAlias), nullptr);
}

TEST_F(CamerasTest, DeletingARunKeepsTheOthers) {
  Register("cam-1");
  const int64_t first = Upload("cam-1", BundledRun()).run.id;
  const int64_t second = Upload("cam-1", BundledRun()).run.id;
  ASSERT_TRUE(cameras_.DeleteRun("cam-1", first).ok());
  auto runs = cameras_.ListRuns("cam-1");
  ASSERT_EQ(runs->size(), 1u);
  EXPECT_EQ(runs->front().id, second);
  EXPECT_EQ(cameras_.DeleteRun("cam-1", first).status().code(), Code::kNotFound);
}

}  // namespace
}  // namespace luxpose::server
