// RunUpload through a real Engine on a temporary SQLite file: a run is visible only once
// finished, an invalid sample rejects the whole run unless skipped, and an upload that
// is never finished stores nothing.
#include "server/domain/run_upload.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "server/domain/engine.h"
#include "server/domain/test_support.h"

namespace luxpose::server {
namespace {

class RunUploadTest : public ::testing::Test {
 protected:
  void SetUp() override {
    EngineOptions options;
    options.db_path = dir_.File("luxpose.db");
    auto engine = Engine::Open(options);
    ASSERT_TRUE(engine.ok()) << engine.status().ToString();
    engine_ = std::move(engine).value();
    Camera camera;
    camera.id = "cam-1";
    ASSERT_TRUE(engine_->cameras().Register(camera).ok());
  }

  std::unique_ptr<RunUpload> Begin(bool skip_invalid) {
    auto upload =
        engine_->cameras().BeginUpload("cam-1", {"note", "run.csv", ""}, skip_invalid);
    EXPECT_TRUE(upload.ok()) << upload.status().ToString();
    return upload.ok() ? std::move(upload).value() : nullptr;
  }

  size_t StoredRuns() { return engine_->cameras().ListRuns("cam-1")->size(); }

  TempDir dir_;
  std::unique_ptr<Engine> engine_;
};

TEST_F(RunUploadTest, AFinishedRunHoldsEverySample) {
  auto upload = Begin(false);
  const auto run = BundledRun();
  for (const Sample& s : run) ASSERT_TRUE(upload->Add(s, std::nullopt).ok());
  EXPECT_EQ(StoredRuns(), 0u);  // invisible until finished
  auto out = upload->Finish();
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->accepted, run.size());
  EXPECT_EQ(out->rejected, 0u);
  auto runs = engine_->cameras().ListRuns("cam-1");
  ASSERT_EQ(runs->size(), 1u);
  EXPECT_EQ(runs->front().samples, static_cast<int64_t>(run.size()));
  EXPECT_EQ(runs->front().meta.note, "note");
}

TEST_F(RunUploadTest, OneInvalidSampleRejectsTheRunAndNamesIt) {
  auto upload = Begin(false);
  auto run = BundledRun();
  run[3].measured.z_mm = std::nan("");
  for (const Sample& s : run) ASSERT_TRUE(upload->Add(s, std::nullopt).ok());
  auto out = upload->Finish();
  ASSERT_EQ(out.status().code(), Code::kInvalidArgument);
  EXPECT_NE(out.status().message().find("sample 4 measured_z_mm"), std::string::npos)
      << out.status().message();
  EXPECT_EQ(StoredRuns(), 0u);
}

TEST_F(RunUploadTest, SkippedInvalidSamplesAreCountedNotStored) {
  auto upload = Begin(true);
  auto run = BundledRun();
  run[0].measured.lux = -1;
  for (const Sample& s : run) ASSERT_TRUE(upload->Add(s, std::nullopt).ok());
  auto out = upload->Finish();
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->accepted, run.size() - 1);
  EXPECT_EQ(out->rejected, 1u);
  ASSERT_EQ(out->problems.size(), 1u);
  EXPECT_EQ(out->problems[0].row, 1u);
  EXPECT_EQ(engine_->cameras().ListRuns("cam-1")->front().samples,
            static_cast<int64_t>(run.size() - 1));
}

TEST_F(RunUploadTest, AnUploadNeverFinishedStoresNothing) {
  const auto run = BundledRun();
  {
    // Past one batch, so that the writer has begun the run in the store.
    auto upload = Begin(false);
    for (size_t i = 0; i < 3 * RunUpload::kBatch; ++i)
      ASSERT_TRUE(upload->Add(run[i % run.size()], std::nullopt).ok());
  }
  EXPECT_EQ(StoredRuns(), 0u);
  auto again = Begin(false);
  for (const Sample& s : run) ASSERT_TRUE(again->Add(s, std::nullopt).ok());
  ASSERT_TRUE(again->Finish().ok());
  EXPECT_EQ(engine_->cameras().ListRuns("cam-1")->front().samples,
            static_cast<int64_t>(run.size()));
}

TEST_F(RunUploadTest, AnUnknownCameraTakesNoUpload) {
  auto upload = engine_->cameras().BeginUpload("cam-2", {}, false);
  EXPECT_EQ(upload.status().code(), Code::kNotFound);
}

}  // namespace
}  // namespace luxpose::server
