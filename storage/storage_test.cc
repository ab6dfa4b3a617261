// Cameras, runs and their samples, and extrinsics in the store, on a real temporary
// SQLite file and on a real PostgreSQL server; the rows COPY sends.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "model/trainer.h"
#include "storage/copy_rows.h"
#include "storage/database.h"
#include "storage/storage_test_support.h"
#include "storage/store.h"

namespace luxpose::storage {
namespace {

TEST_P(StoreTest, CameraRoundTripAndDuplicate) {
  AddCamera("cam-1");
  auto got = store_->cameras().Get("cam-1");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->cell_id, "cell-1");
  EXPECT_EQ(got->boundaries_lux, (std::vector<double>{165, 200}));
  EXPECT_GT(got->created_at_unix, 0);
  Camera again;
  again.id = "cam-1";
  EXPECT_EQ(store_->cameras().Create(again).status().code(), Code::kAlreadyExists);
  EXPECT_EQ(store_->cameras().Get("nope").status().code(), Code::kNotFound);
}

TEST_P(StoreTest, RunRoundTripKeepsEverySample) {
  AddCamera("cam-1");
  auto samples = Acteck();
  samples[3].stop = 3;
  auto run = store_->runs().Insert("cam-1", {"first", "acteck_cw760.csv", ""}, samples);
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_EQ(run->samples, 41);
  EXPECT_EQ(run->lux_min, 26);
  EXPECT_EQ(run->lux_max, 250);
  auto set = store_->runs().LoadTrainingSet("cam-1", {});
  ASSERT_TRUE(set.ok());
  ASSERT_EQ(set->samples.size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(set->samples[i].measured.z_mm, samples[i].measured.z_mm);
    EXPECT_EQ(set->samples[i].true_z_mm, samples[i].true_z_mm);
    EXPECT_EQ(set->samples[i].stop, samples[i].stop);
  }
  auto runs = store_->runs().List("cam-1");
  ASSERT_TRUE(runs.ok());
  ASSERT_EQ(runs->size(), 1u);
  EXPECT_EQ((*runs)[0].meta.source_file, "acteck_cw760.csv");
  EXPECT_NEAR((*runs)[0].measured_z_min_mm, 322.78812, 1e-9);
}

TEST_P(StoreTest, FailedUploadLeavesNothing) {
  AddCamera("cam-1");
  // The samples table has NOT NULL columns; a NaN binds as NULL and fails the insert
  // part-way through the run.
  auto samples = Acteck();
  samples[30].true_y_mm = std::nan("");
  auto run = store_->runs().Insert("cam-1", {}, samples);
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(CountRows("runs"), 0);
  EXPECT_EQ(CountRows("samples"), 0);
  EXPECT_TRUE(store_->runs().Insert("cam-1", {}, Acteck()).ok());
  EXPECT_EQ(CountRows("samples"), 41);
}

TEST_P(StoreTest, UploadToUnknownCameraIsNotFound) {
  EXPECT_EQ(store_->runs().Insert("ghost", {}, Acteck()).status().code(),
            Code::kNotFound);
  EXPECT_EQ(CountRows("runs"), 0);
}

TEST_P(StoreTest, AnIdempotencyKeyCompletesOneRunPerCamera) {
  AddCamera("cam-1");
  AddCamera("cam-2");
  auto samples = Acteck();
  auto first = store_->runs().Insert("cam-1", {"first", "", "key-1"}, samples);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(first->meta.idempotency_key, "key-1");
  // The same key again, in one step or streamed: refused, and nothing is left behind.
  EXPECT_EQ(
      store_->runs().Insert("cam-1", {"again", "", "key-1"}, samples).status().code(),
      Code::kAlreadyExists);
  auto id = store_->runs().Begin("cam-1", {"streamed", "", ""});
  ASSERT_TRUE(store_->runs().AppendSamples(*id, 0, samples).ok());
  EXPECT_EQ(store_->runs().Complete(*id, 41, SpanOf(samples), "key-1").status().code(),
            Code::kAlreadyExists);
  ASSERT_TRUE(store_->runs().Abandon(*id).ok());
  EXPECT_EQ(CountRows("runs"), 1);
  EXPECT_EQ(CountRows("samples"), 41);
  auto found = store_->runs().FindByKey("cam-1", "key-1");
  ASSERT_TRUE(found.ok() && *found);
  EXPECT_EQ((*found)->id, first->id);
  EXPECT_FALSE(*store_->runs().FindByKey("cam-1", "key-2"));
  // Keys are per camera, and runs without one never collide.
  EXPECT_TRUE(
      store_->runs().Insert("cam-2", {"other camera", "", "key-1"}, samples).ok());
  EXPECT_TRUE(store_->runs().Insert("cam-1", {"no key", "", ""}, samples).ok());
  EXPECT_TRUE(store_->runs().Insert("cam-1", {"no key", "", ""}, samples).ok());
  EXPECT_EQ(CountRows("runs"), 4);
  // A deleted run frees its key.
  ASSERT_TRUE(store_->runs().Delete("cam-1", first->id).ok());
  EXPECT_TRUE(
      store_->runs().Insert("cam-1", {"after delete", "", "key-1"}, samples).ok());
}

TEST_P(StoreTest, StreamedRunIsInvisibleUntilCompleteAndGoneIfNeverCompleted) {
  AddCamera("cam-1");
  auto samples = Acteck();
  std::vector<Sample> head(samples.begin(), samples.begin() + 20);
  std::vector<Sample> tail(samples.begin() + 20, samples.end());

  auto id = store_->runs().Begin("cam-1", {"streamed", "", ""});
  ASSERT_TRUE(id.ok()) << id.status().ToString();
  ASSERT_TRUE(store_->runs().AppendSamples(*id, 0, head).ok());
  EXPECT_TRUE(store_->runs().List("cam-1")->empty());
  EXPECT_TRUE(store_->runs().LoadTrainingSet("cam-1", {})->samples.empty());
  EXPECT_EQ(store_->runs().LoadTrainingSet("cam-1", {*id}).status().code(),
            Code::kNotFound);
  EXPECT_EQ(store_->runs().CountRunsAndSamples()->second, 0);
  ASSERT_TRUE(store_->runs().AppendSamples(*id, 20, tail).ok());
  auto run = store_->runs().Complete(*id, 41, SpanOf(samples));
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_EQ(run->samples, 41);
  EXPECT_EQ(run->lux_min, 26);
  auto set = store_->runs().LoadTrainingSet("cam-1", {});
  ASSERT_EQ(set->samples.size(), 41u);
  for (size_t i = 0; i < samples.size(); ++i)
    EXPECT_EQ(set->samples[i].measured.z_mm, samples[i].measured.z_mm) << i;
  // Completing twice is refused; the run stays as it was.
  EXPECT_EQ(store_->runs().Complete(*id, 1, SpanOf(head)).status().code(),
            Code::kAborted);
  EXPECT_EQ(store_->runs().List("cam-1")->at(0).samples, 41);

  // A run abandoned on purpose, and one left behind by a server that died.
  auto abandoned = store_->runs().Begin("cam-1", {});
  ASSERT_TRUE(store_->runs().AppendSamples(*abandoned, 0, head).ok());
  ASSERT_TRUE(store_->runs().Abandon(*abandoned).ok());
  auto left = store_->runs().Begin("cam-1", {});
  ASSERT_TRUE(store_->runs().AppendSamples(*left, 0, head).ok());
  EXPECT_EQ(CountRows("samples"), 41 + 20);
  Reopen();
  EXPECT_EQ(CountRows("runs"), 1);
  EXPECT_EQ(CountRows("samples"), 41);

  // A camera deleted during an upload: the next batch is refused.
  auto orphan = store_->runs().Begin("cam-1", {});
  ASSERT_TRUE(store_->cameras().Delete("cam-1").ok());
  EXPECT_EQ(store_->runs().AppendSamples(*orphan, 0, head).code(), Code::kAborted);
  EXPECT_EQ(CountRows("samples"), 0);
}

TEST_P(StoreTest, QueriesAreScopedByCamera) {
  AddCamera("cam-1");
  AddCamera("cam-2");
  auto run = store_->runs().Insert("cam-1", {}, Acteck());
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(store_->runs().Delete("cam-2", run->id).status().code(), Code::kNotFound);
  EXPECT_EQ(store_->runs().LoadTrainingSet("cam-2", {run->id}).status().code(),
            Code::kNotFound);
  EXPECT_TRUE(store_->runs().List("cam-2")->empty());
  auto deleted = store_->runs().Delete("cam-1", run->id);
  ASSERT_TRUE(deleted.ok());
  EXPECT_EQ(*deleted, 41);
  EXPECT_EQ(CountRows("samples"), 0);
}

TEST_P(StoreTest, DeletingACameraCascades) {
  AddCamera("cam-1");
  AddCamera("cam-2");
  ASSERT_TRUE(store_->runs().Insert("cam-1", {}, Acteck()).ok());
  ASSERT_TRUE(store_->runs().Insert("cam-2", {}, Acteck()).ok());
  auto model = TrainModel(Acteck(), TrainOptions{});
  model->camera_id = "cam-1";
  ASSERT_TRUE(store_->versions().Insert(*model).ok());
  auto d = store_->cameras().Delete("cam-1");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->runs, 1);
  EXPECT_EQ(d->samples, 41);
  EXPECT_EQ(d->versions, 1);
  EXPECT_EQ(CountRows("samples"), 41);
  EXPECT_EQ(CountRows("range_models"), 0);
  EXPECT_EQ(CountRows("model_versions"), 0);
  EXPECT_EQ(store_->cameras().Delete("cam-1").status().code(), Code::kNotFound);
  EXPECT_TRUE(store_->cameras().Get("cam-2").ok());
}

TEST_P(StoreTest, VisionConfigAndDetectionStatsRoundTrip) {
  Camera c;
  c.id = "cam-v";
  c.vision =
      VisionConfig{{812.5, 810, 320, 240, {-0.1, 0.01, 0.001, 0.002, 0.003}, 640, 480},
                   {"DICT_APRILTAG_36h11", {3, 7}, 55}};
  ASSERT_TRUE(store_->cameras().Create(c).ok());
  auto samples = Acteck();
  samples[2].detection = DetectionStats{5, 3, 2, 0.1, 0.2, 0.3, 0.25, 0.6, 1};
  ASSERT_TRUE(store_->runs().Insert("cam-v", {}, samples).ok());
  Reopen();
  auto got = store_->cameras().Get("cam-v");
  ASSERT_TRUE(got.ok() && got->vision);
  EXPECT_EQ(got->vision->intrinsics.fx, 812.5);
  EXPECT_EQ(got->vision->intrinsics.Coefficient(4), 0.003);
  EXPECT_EQ(got->vision->intrinsics.height, 480);
  EXPECT_EQ(got->vision->marker.dictionary, "DICT_APRILTAG_36h11");
  EXPECT_EQ(got->vision->marker.ids, (std::vector<int>{3, 7}));
  EXPECT_EQ(got->vision->marker.side_mm, 55);
  auto set = store_->runs().LoadTrainingSet("cam-v", {});
  ASSERT_TRUE(set.ok());
  EXPECT_FALSE(set->samples[1].detection);
  ASSERT_TRUE(set->samples[2].detection);
  EXPECT_EQ(set->samples[2].detection->frames_used, 3);
  EXPECT_EQ(set->samples[2].detection->z_spread_mm, 0.3);
  EXPECT_EQ(set->samples[2].detection->ambiguity, 0.6);
  EXPECT_EQ(set->samples[2].detection->frames_outliers, 1);
}

// Sample numbers come back bit for bit, whichever way they went in (COPY's text on
// PostgreSQL, bound parameters on SQLite), and a missing stop stays missing.
TEST_P(StoreTest, SampleNumbersRoundTripExactly) {
  AddCamera("cam-1");
  auto samples = Acteck();
  samples[0].measured = {0.1 + 0.2, -1.0 / 3, 1e-7 + 480, 123456.789012345678};
  samples[0].true_z_mm = std::nextafter(470.0, 500.0);
  samples[1].stop.reset();
  samples[2].stop = -7;
  ASSERT_TRUE(store_->runs().Insert("cam-1", {}, samples).ok());
  Reopen();
  auto set = store_->runs().LoadTrainingSet("cam-1", {});
  ASSERT_TRUE(set.ok()) << set.status().ToString();
  ASSERT_EQ(set->samples.size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& a = samples[i];
    const Sample& b = set->samples[i];
    EXPECT_EQ(a.measured.x_mm, b.measured.x_mm) << i;
    EXPECT_EQ(a.measured.y_mm, b.measured.y_mm) << i;
    EXPECT_EQ(a.measured.z_mm, b.measured.z_mm) << i;
    EXPECT_EQ(a.measured.lux, b.measured.lux) << i;
    EXPECT_EQ(a.true_z_mm, b.true_z_mm) << i;
    EXPECT_EQ(a.stop, b.stop) << i;
  }
}

// Extrinsics keep their history: each set or clear is a change, a rollback undoes the
// latest change in force (repeatably), and they go with their camera.
TEST_P(StoreTest, ExtrinsicsHistoryAndRollback) {
  AddCamera("cam-1");
  AddCamera("cam-2");
  EXPECT_FALSE(*store_->extrinsics().Current("cam-1"));
  Extrinsics e;
  e.transform.rotation =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  e.transform.translation_mm = {1.5, -2.25, 300.125};
  e.source = "pairs";
  e.pairs = 12;
  e.rms_mm = 0.07;
  e.max_residual_mm = 0.15;
  auto first = store_->extrinsics().Set("cam-1", e, "op-1");
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  ASSERT_TRUE(*first);
  EXPECT_GT((*first)->id, 0);
  Extrinsics moved = e;
  moved.transform.translation_mm.x() = 10;
  moved.source = "matrix";
  auto second = store_->extrinsics().Set("cam-1", moved, "op-2");
  ASSERT_TRUE(second.ok());
  ASSERT_TRUE(store_->extrinsics().Set("cam-1", std::nullopt, "op-3").ok());  // clear
  ASSERT_TRUE(store_->extrinsics().Set("cam-2", e, "op-1").ok());
  EXPECT_EQ(store_->extrinsics().Set("cam-9", e, "op-1").status().code(),
            Code::kNotFound);

  Reopen();
  EXPECT_FALSE(*store_->extrinsics().Current("cam-1"));  // cleared
  auto all = store_->extrinsics().AllCurrent();
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 1u);
  EXPECT_EQ((*all)[0].first, "cam-2");
  // Undo the clear: the matrix is back; undo that: the fit; then nothing.
  auto back = store_->extrinsics().Rollback("cam-1");
  ASSERT_TRUE(back.ok() && *back) << back.status().ToString();
  EXPECT_EQ((*back)->id, (*second)->id);
  EXPECT_EQ((*back)->transform.translation_mm.x(), 10);
  back = store_->extrinsics().Rollback("cam-1");
  ASSERT_TRUE(back.ok() && *back);
  const Extrinsics& got = **back;
  EXPECT_EQ(got.transform.rotation, e.transform.rotation);  // bit for bit
  EXPECT_EQ(got.transform.translation_mm, e.transform.translation_mm);
  EXPECT_EQ(got.transform.scale, 1);
  EXPECT_EQ(got.source, "pairs");
  EXPECT_EQ(got.pairs, 12);
  EXPECT_EQ(got.rms_mm, 0.07);
  EXPECT_EQ(got.set_by, "op-1");
  EXPECT_GT(got.set_at_unix, 0);
  back = store_->extrinsics().Rollback("cam-1");
  ASSERT_TRUE(back.ok());
  EXPECT_FALSE(*back);
  EXPECT_EQ(store_->extrinsics().Rollback("cam-1").status().code(),
            Code::kFailedPrecondition);

  auto history = store_->extrinsics().History("cam-1");
  ASSERT_TRUE(history.ok());
  ASSERT_EQ(history->size(), 3u);
  EXPECT_TRUE((*history)[2].cleared);
  EXPECT_EQ((*history)[2].extrinsics.set_by, "op-3");
  for (const auto& c : *history) EXPECT_TRUE(c.rolled_back);

  ASSERT_TRUE(store_->cameras().Delete("cam-1").ok());
  EXPECT_EQ(CountRows("camera_extrinsics"), 1);
}

// COPY's binary format: a header, per row its field count and each field as a length
// (-1: NULL) and network-order bytes, then a trailer.
TEST(CopyRows, WritesPostgresBinaryRows) {
  CopyRows rows;
  rows.Int(int64_t{-2}).Double(1.5).Text("a\tb").Null();
  rows.EndRow();
  rows.Double(std::nan("")).EndRow();  // NaN is NULL, as a bound parameter
  EXPECT_EQ(rows.rows(), 2u);
  const std::string data = rows.Take();
  const std::string expected =
      std::string("PGCOPY\n\377\r\n\0", 11) + std::string(8, '\0') +    // header
      std::string("\0\4", 2) +                                          // 4 fields
      std::string("\0\0\0\x08", 4) + std::string(7, '\xff') + "\xfe" +  // -2
      std::string("\0\0\0\x08", 4) + std::string("\x3f\xf8", 2) + std::string(6, '\0') +
      std::string("\0\0\0\x03", 4) + "a\tb" +            // text
      std::string(4, '\xff') +                           // NULL
      std::string("\0\1", 2) + std::string(4, '\xff') +  // 1 field: NULL
      std::string(2, '\xff');                            // trailer
  EXPECT_EQ(data, expected);
}

// Every distortion term and the lens model; an image size left to the first frame is
// set once.
TEST_P(StoreTest, LensModelsAndAnImageSizeSetByTheFirstFrame) {
  Camera c;
  c.id = "fisheye";
  c.vision = VisionConfig{{700, 701, 640, 360, {0.05, -0.01, 0.002, -0.0005}, 0, 0},
                          {"DICT_6X6_250", {}, 40}};
  c.vision->intrinsics.model = DistortionModel::kFisheye;
  ASSERT_TRUE(store_->cameras().Create(c).ok());
  Camera rational = c;
  rational.id = "rational";
  rational.vision->intrinsics = {800, 800, 320, 240, {}, 640, 480};
  for (int i = 0; i < 14; ++i)
    rational.vision->intrinsics.distortion.push_back(0.001 * i);
  ASSERT_TRUE(store_->cameras().Create(rational).ok());
  Reopen();
  auto got = store_->cameras().Get("fisheye");
  ASSERT_TRUE(got.ok() && got->vision) << got.status().ToString();
  EXPECT_EQ(got->vision->intrinsics.model, DistortionModel::kFisheye);
  EXPECT_EQ(got->vision->intrinsics.distortion, c.vision->intrinsics.distortion);
  EXPECT_FALSE(got->vision->intrinsics.HasImageSize());
  EXPECT_EQ(store_->cameras().Get("rational")->vision->intrinsics.distortion,
            rational.vision->intrinsics.distortion);

  auto sized = store_->cameras().SetImageSizeIfUnset("fisheye", 1280, 720);
  ASSERT_TRUE(sized.ok()) << sized.status().ToString();
  EXPECT_EQ(sized->vision->intrinsics.width, 1280);
  EXPECT_EQ(store_->cameras()
                .SetImageSizeIfUnset("fisheye", 640, 360)
                ->vision->intrinsics.width,
            1280);  // a size once set stays
  EXPECT_EQ(store_->cameras()
                .SetImageSizeIfUnset("rational", 1280, 960)
                ->vision->intrinsics.width,
            640);
  EXPECT_EQ(store_->cameras().SetImageSizeIfUnset("ghost", 640, 480).status().code(),
            Code::kNotFound);
}

INSTANTIATE_TEST_SUITE_P(Engines, StoreTest,
                         ::testing::Values(Dialect::kSqlite, Dialect::kPostgres),
                         EngineName);

}  // namespace
}  // namespace luxpose::storage
