// Storage on a real temporary SQLite file and on a real PostgreSQL server.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <thread>

#include "client/run_csv.h"
#include "model/trainer.h"
#include "storage/copy_rows.h"
#include "storage/database.h"
#include "storage/migrations.h"
#include "storage/store.h"

namespace luxpose::storage {
namespace {

namespace fs = std::filesystem;

// The whole suite runs on both engines: SQLite on a temporary file, and PostgreSQL on
// the server named by LUXPOSE_TEST_PG_URL (scripts/test starts a throwaway cluster), in
// a schema of its own per test so that tests may run in parallel.
class StoreTest : public ::testing::TestWithParam<Dialect> {
 protected:
  bool postgres() const { return GetParam() == Dialect::kPostgres; }

  void SetUp() override {
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    name = name.substr(0, name.find('/'));
    if (postgres()) {
      const char* url = std::getenv("LUXPOSE_TEST_PG_URL");
      if (url == nullptr || *url == 0) {
        if (std::getenv("LUXPOSE_REQUIRE_PG"))
          FAIL() << "LUXPOSE_REQUIRE_PG is set but LUXPOSE_TEST_PG_URL is not";
        GTEST_SKIP() << "no PostgreSQL: set LUXPOSE_TEST_PG_URL (scripts/test does)";
      }
      schema_ = "t" + std::to_string(::getpid());
      admin_url_ = url;
      auto admin = Database::Open(admin_url_);
      ASSERT_TRUE(admin.ok()) << admin.status().ToString();
      ASSERT_TRUE(admin
                      ->Exec("DROP SCHEMA IF EXISTS " + schema_ +
                             " CASCADE; CREATE SCHEMA " + schema_)
                      .ok());
      where_ = admin_url_ + (admin_url_.find('?') == std::string::npos ? "?" : "&") +
               "options=-csearch_path%3D" + schema_;
    } else {
      dir_ = fs::temp_directory_path() /
             ("luxpose-store-" + std::to_string(::getpid()) + "-" + name);
      fs::remove_all(dir_);
      fs::create_directories(dir_);
      where_ = (dir_ / "luxpose.db").string();
    }
    Reopen();
  }
  void TearDown() override {
    store_.reset();
    if (!schema_.empty()) {
      auto admin = Database::Open(admin_url_);
      if (admin.ok()) (void)admin->Exec("DROP SCHEMA IF EXISTS " + schema_ + " CASCADE");
    }
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  void Reopen() {
    store_.reset();
    auto s = Store::Open(where_);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    store_ = std::move(s).value();
  }
  Camera AddCamera(const std::string& id) {
    Camera c;
    c.id = id;
    c.cell_id = "cell-1";
    c.boundaries_lux = {165, 200};
    auto r = store_->CreateCamera(c);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return *r;
  }
  static std::vector<Sample> Acteck() {
    return *ReadRunCsv(std::string(LUXPOSE_DATA_DIR) + "/acteck_cw760.csv");
  }
  // A second connection, beside the store's.
  Database Raw() {
    auto db = Database::Open(where_);
    EXPECT_TRUE(db.ok()) << db.status().ToString();
    return std::move(db).value();
  }
  int64_t CountRows(const std::string& table) {
    Database db = Raw();
    auto st = db.Prepare("SELECT COUNT(*) FROM " + table);
    EXPECT_TRUE(st.ok() && st->Step());
    return st->Int(0);
  }

  std::string where_;
  std::string admin_url_, schema_;
  fs::path dir_;
  std::unique_ptr<Store> store_;
};

TEST_P(StoreTest, CameraRoundTripAndDuplicate) {
  AddCamera("cam-1");
  auto got = store_->GetCamera("cam-1");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->cell_id, "cell-1");
  EXPECT_EQ(got->boundaries_lux, (std::vector<double>{165, 200}));
  EXPECT_GT(got->created_at_unix, 0);
  Camera again;
  again.id = "cam-1";
  EXPECT_EQ(store_->CreateCamera(again).status().code(), Code::kAlreadyExists);
  EXPECT_EQ(store_->GetCamera("nope").status().code(), Code::kNotFound);
}

TEST_P(StoreTest, RunRoundTripKeepsEverySample) {
  AddCamera("cam-1");
  auto samples = Acteck();
  samples[3].stop = 3;
  auto run = store_->InsertRun("cam-1", {"first", "acteck_cw760.csv", ""}, samples);
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_EQ(run->samples, 41);
  EXPECT_EQ(run->lux_min, 26);
  EXPECT_EQ(run->lux_max, 250);
  auto set = store_->LoadTrainingSet("cam-1", {});
  ASSERT_TRUE(set.ok());
  ASSERT_EQ(set->samples.size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(set->samples[i].measured.z_mm, samples[i].measured.z_mm);
    EXPECT_EQ(set->samples[i].true_z_mm, samples[i].true_z_mm);
    EXPECT_EQ(set->samples[i].stop, samples[i].stop);
  }
  auto runs = store_->ListRuns("cam-1");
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
  auto run = store_->InsertRun("cam-1", {}, samples);
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(CountRows("runs"), 0);
  EXPECT_EQ(CountRows("samples"), 0);
  EXPECT_TRUE(store_->InsertRun("cam-1", {}, Acteck()).ok());
  EXPECT_EQ(CountRows("samples"), 41);
}

TEST_P(StoreTest, UploadToUnknownCameraIsNotFound) {
  EXPECT_EQ(store_->InsertRun("ghost", {}, Acteck()).status().code(), Code::kNotFound);
  EXPECT_EQ(CountRows("runs"), 0);
}

TEST_P(StoreTest, AnIdempotencyKeyCompletesOneRunPerCamera) {
  AddCamera("cam-1");
  AddCamera("cam-2");
  auto samples = Acteck();
  auto first = store_->InsertRun("cam-1", {"first", "", "key-1"}, samples);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(first->meta.idempotency_key, "key-1");
  // The same key again, in one step or streamed: refused, and nothing is left behind.
  EXPECT_EQ(store_->InsertRun("cam-1", {"again", "", "key-1"}, samples).status().code(),
            Code::kAlreadyExists);
  auto id = store_->BeginRun("cam-1", {"streamed", "", ""});
  ASSERT_TRUE(store_->AppendSamples(*id, 0, samples).ok());
  EXPECT_EQ(store_->CompleteRun(*id, 41, SpanOf(samples), "key-1").status().code(),
            Code::kAlreadyExists);
  ASSERT_TRUE(store_->AbandonRun(*id).ok());
  EXPECT_EQ(CountRows("runs"), 1);
  EXPECT_EQ(CountRows("samples"), 41);
  auto found = store_->FindRunByKey("cam-1", "key-1");
  ASSERT_TRUE(found.ok() && *found);
  EXPECT_EQ((*found)->id, first->id);
  EXPECT_FALSE(*store_->FindRunByKey("cam-1", "key-2"));
  // Keys are per camera, and runs without one never collide.
  EXPECT_TRUE(store_->InsertRun("cam-2", {"other camera", "", "key-1"}, samples).ok());
  EXPECT_TRUE(store_->InsertRun("cam-1", {"no key", "", ""}, samples).ok());
  EXPECT_TRUE(store_->InsertRun("cam-1", {"no key", "", ""}, samples).ok());
  EXPECT_EQ(CountRows("runs"), 4);
  // A deleted run frees its key.
  ASSERT_TRUE(store_->DeleteRun("cam-1", first->id).ok());
  EXPECT_TRUE(store_->InsertRun("cam-1", {"after delete", "", "key-1"}, samples).ok());
}

TEST_P(StoreTest, StreamedRunIsInvisibleUntilCompleteAndGoneIfNeverCompleted) {
  AddCamera("cam-1");
  auto samples = Acteck();
  std::vector<Sample> head(samples.begin(), samples.begin() + 20);
  std::vector<Sample> tail(samples.begin() + 20, samples.end());

  auto id = store_->BeginRun("cam-1", {"streamed", "", ""});
  ASSERT_TRUE(id.ok()) << id.status().ToString();
  ASSERT_TRUE(store_->AppendSamples(*id, 0, head).ok());
  EXPECT_TRUE(store_->ListRuns("cam-1")->empty());
  EXPECT_TRUE(store_->LoadTrainingSet("cam-1", {})->samples.empty());
  EXPECT_EQ(store_->LoadTrainingSet("cam-1", {*id}).status().code(), Code::kNotFound);
  EXPECT_EQ(store_->CountRunsAndSamples()->second, 0);
  ASSERT_TRUE(store_->AppendSamples(*id, 20, tail).ok());
  auto run = store_->CompleteRun(*id, 41, SpanOf(samples));
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_EQ(run->samples, 41);
  EXPECT_EQ(run->lux_min, 26);
  auto set = store_->LoadTrainingSet("cam-1", {});
  ASSERT_EQ(set->samples.size(), 41u);
  for (size_t i = 0; i < samples.size(); ++i)
    EXPECT_EQ(set->samples[i].measured.z_mm, samples[i].measured.z_mm) << i;
  // Completing twice is refused; the run stays as it was.
  EXPECT_EQ(store_->CompleteRun(*id, 1, SpanOf(head)).status().code(), Code::kAborted);
  EXPECT_EQ(store_->ListRuns("cam-1")->at(0).samples, 41);

  // A run abandoned on purpose, and one left behind by a server that died.
  auto abandoned = store_->BeginRun("cam-1", {});
  ASSERT_TRUE(store_->AppendSamples(*abandoned, 0, head).ok());
  ASSERT_TRUE(store_->AbandonRun(*abandoned).ok());
  auto left = store_->BeginRun("cam-1", {});
  ASSERT_TRUE(store_->AppendSamples(*left, 0, head).ok());
  EXPECT_EQ(CountRows("samples"), 41 + 20);
  Reopen();
  EXPECT_EQ(CountRows("runs"), 1);
  EXPECT_EQ(CountRows("samples"), 41);

  // A camera deleted during an upload: the next batch is refused.
  auto orphan = store_->BeginRun("cam-1", {});
  ASSERT_TRUE(store_->DeleteCamera("cam-1").ok());
  EXPECT_EQ(store_->AppendSamples(*orphan, 0, head).code(), Code::kAborted);
  EXPECT_EQ(CountRows("samples"), 0);
}

TEST_P(StoreTest, QueriesAreScopedByCamera) {
  AddCamera("cam-1");
  AddCamera("cam-2");
  auto run = store_->InsertRun("cam-1", {}, Acteck());
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(store_->DeleteRun("cam-2", run->id).status().code(), Code::kNotFound);
  EXPECT_EQ(store_->LoadTrainingSet("cam-2", {run->id}).status().code(), Code::kNotFound);
  EXPECT_TRUE(store_->ListRuns("cam-2")->empty());
  auto deleted = store_->DeleteRun("cam-1", run->id);
  ASSERT_TRUE(deleted.ok());
  EXPECT_EQ(*deleted, 41);
  EXPECT_EQ(CountRows("samples"), 0);
}

TEST_P(StoreTest, ModelVersionsRoundTripAndAreImmutable) {
  AddCamera("cam-1");
  auto run = store_->InsertRun("cam-1", {}, Acteck());
  TrainOptions options;
  options.light_ranges = *LightRanges::Make({165, 200});
  // Fixed ranges with z² and lux·z: every stored part of a version is exercised.
  options.method = Method::kFixed;
  options.features = FeatureSet(true, true);
  auto model = TrainModel(store_->LoadTrainingSet("cam-1", {})->samples, options);
  ASSERT_TRUE(model.ok());
  model->camera_id = "cam-1";
  model->run_ids = {run->id};
  model->trained_at_unix = 1700000000;
  model->server_build = "test";
  model->methods[0].not_compared = "judged on 31 of the 41 stops the others were";
  auto v1 = store_->InsertModelVersion(*model);
  auto v2 = store_->InsertModelVersion(*model);
  ASSERT_TRUE(v1.ok()) << v1.status().ToString();
  EXPECT_EQ(*v1, 1);
  EXPECT_EQ(*v2, 2);

  Reopen();
  auto got = store_->GetModelVersion("cam-1", 1);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got->run_ids, model->run_ids);
  EXPECT_EQ(got->light_ranges.boundaries(), (std::vector<double>{165, 200}));
  ASSERT_EQ(got->ranges.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(got->ranges[i].fit->coef.intercept, model->ranges[i].fit->coef.intercept);
    EXPECT_EQ(got->ranges[i].fit->coef.lux, model->ranges[i].fit->coef.lux);
    EXPECT_EQ(got->ranges[i].fit->span.z_max_mm, model->ranges[i].fit->span.z_max_mm);
    const Span& want = model->ranges[i].fit->span;
    const Span& span = got->ranges[i].fit->span;
    ASSERT_TRUE(want.LateralKnown());
    EXPECT_EQ(
        std::vector<double>({span.x_min_mm, span.x_max_mm, span.y_min_mm, span.y_max_mm}),
        std::vector<double>(
            {want.x_min_mm, want.x_max_mm, want.y_min_mm, want.y_max_mm}));
    ASSERT_TRUE(want.ImageKnown());
    EXPECT_EQ(std::vector<double>({span.u_min, span.u_max, span.v_min, span.v_max}),
              std::vector<double>({want.u_min, want.u_max, want.v_min, want.v_max}));
    // What the range answers, with the edge checks that widened it.
    const RangeModel& r = got->ranges[i];
    ASSERT_TRUE(r.lux_edges.checked && r.z_edges.checked);
    EXPECT_EQ(r.AnswersLuxFrom(), model->ranges[i].AnswersLuxFrom());
    EXPECT_EQ(r.AnswersLuxTo(), model->ranges[i].AnswersLuxTo());
    EXPECT_EQ(r.AnswersZFrom(), model->ranges[i].AnswersZFrom());
    EXPECT_EQ(r.AnswersZTo(), model->ranges[i].AnswersZTo());
    EXPECT_EQ(r.z_edges.high.held_out, model->ranges[i].z_edges.high.held_out);
    EXPECT_EQ(r.lux_edges.low.tested, model->ranges[i].lux_edges.low.tested);
    EXPECT_EQ(got->ranges[i].fit->coef.z2, model->ranges[i].fit->coef.z2);
    EXPECT_EQ(got->ranges[i].fit->coef.lux_z, model->ranges[i].fit->coef.lux_z);
    EXPECT_NE(got->ranges[i].fit->coef.z2, 0);
  }
  EXPECT_EQ(got->method, Method::kFixed);
  EXPECT_EQ(got->features, FeatureSet(true, true));
  ASSERT_EQ(got->candidates.size(), model->candidates.size());
  for (size_t i = 0; i < got->candidates.size(); ++i) {
    EXPECT_EQ(got->candidates[i].method, model->candidates[i].method);
    EXPECT_EQ(got->candidates[i].nested.mae_mm, model->candidates[i].nested.mae_mm);
    EXPECT_EQ(got->candidates[i].served, model->candidates[i].served);
  }
  ASSERT_EQ(got->methods.size(), model->methods.size());
  EXPECT_EQ(got->holdout.nested.mae_mm, model->holdout.nested.mae_mm);
  EXPECT_EQ(got->interval.abs_residuals, model->interval.abs_residuals);
  EXPECT_EQ(got->interval.count, 41u);
  EXPECT_EQ(got->interval.coverage, model->interval.coverage);
  // The interval's scale, every scale judged, and the stops behind them.
  const IntervalCalibration& ic = got->interval;
  EXPECT_EQ(ic.scale.kind, model->interval.scale.kind);
  EXPECT_EQ(ic.scale.intercept, model->interval.scale.intercept);
  EXPECT_EQ(ic.scale.slope, model->interval.scale.slope);
  EXPECT_EQ(ic.scale.floor, model->interval.scale.floor);
  EXPECT_EQ(ic.score_rms, model->interval.score_rms);
  EXPECT_GT(ic.score_rms, 0);
  EXPECT_EQ(ic.stops, 41u);
  EXPECT_EQ(ic.required_coverage, model->interval.required_coverage);
  ASSERT_EQ(ic.scale_candidates.size(), model->interval.scale_candidates.size());
  for (size_t k = 0; k < ic.scale_candidates.size(); ++k) {
    const ScaleCandidate& a = ic.scale_candidates[k];
    const ScaleCandidate& b = model->interval.scale_candidates[k];
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.mean_interval_score_mm, b.mean_interval_score_mm);
    EXPECT_EQ(a.by_depth.size(), 3u);
    EXPECT_EQ(a.valid, b.valid);
    EXPECT_EQ(a.chosen, b.chosen);
  }
  for (size_t i = 0; i < got->candidates.size(); ++i)
    EXPECT_EQ(got->candidates[i].stops, model->candidates[i].stops);
  EXPECT_EQ(got->methods[0].stops, 41u);
  EXPECT_EQ(got->methods[0].not_compared, model->methods[0].not_compared);
  EXPECT_EQ(got->lateral_x.note, model->lateral_x.note);
  EXPECT_FALSE(got->lateral_x.corrected);
  EXPECT_TRUE(std::isinf(got->ranges[2].lux_hi));
  EXPECT_EQ(got->simple.coef.z, model->simple.coef.z);
  EXPECT_EQ(got->holdout.ranged.mae_mm, model->holdout.ranged.mae_mm);
  EXPECT_EQ(got->raw.mae_mm, model->raw.mae_mm);
  auto listed = store_->ListModelVersions("cam-1");
  ASSERT_TRUE(listed.ok() && !listed->empty());
  EXPECT_EQ(listed->back().version, 2);
  EXPECT_EQ(store_->ListModelVersions("cam-1")->size(), 2u);
  EXPECT_EQ(store_->GetModelVersion("cam-1", 9).status().code(), Code::kNotFound);

  Status update = Raw().Exec("UPDATE range_models SET intercept = 0");
  EXPECT_FALSE(update.ok());
  EXPECT_NE(update.message().find("immutable"), std::string::npos) << update.ToString();
}

TEST_P(StoreTest, DeletingACameraCascades) {
  AddCamera("cam-1");
  AddCamera("cam-2");
  ASSERT_TRUE(store_->InsertRun("cam-1", {}, Acteck()).ok());
  ASSERT_TRUE(store_->InsertRun("cam-2", {}, Acteck()).ok());
  auto model = TrainModel(Acteck(), TrainOptions{});
  model->camera_id = "cam-1";
  ASSERT_TRUE(store_->InsertModelVersion(*model).ok());
  auto d = store_->DeleteCamera("cam-1");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->runs, 1);
  EXPECT_EQ(d->samples, 41);
  EXPECT_EQ(d->versions, 1);
  EXPECT_EQ(CountRows("samples"), 41);
  EXPECT_EQ(CountRows("range_models"), 0);
  EXPECT_EQ(CountRows("model_versions"), 0);
  EXPECT_EQ(store_->DeleteCamera("cam-1").status().code(), Code::kNotFound);
  EXPECT_TRUE(store_->GetCamera("cam-2").ok());
}

// A verification keeps its measurement, truth and every answer (a refusal too), reads
// back oldest first from a time on, and goes with its camera.
TEST_P(StoreTest, VerificationsRoundTripAndGoWithTheirCamera) {
  AddCamera("cam-1");
  AddCamera("cam-2");
  Verification v;
  v.camera_id = "cam-1";
  v.measured = {1.5, -2.5, 480.25, 210};
  v.true_z_mm = 470.5;
  v.true_x_mm = 1.25;
  v.measured_at_us = 2'000'000;
  VerifiedAnswer production{"production", 3, true, "", 1.0, -2.0, 471.0, true, 466, 476};
  // A refusal with what COPY's text format must escape.
  VerifiedAnswer shadow{"shadow", 4, false, "lux 210\tis outside\nthe trained \\N span"};
  v.answers = {production, shadow};
  auto first = store_->InsertVerification(v);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  v.measured_at_us = 1'000'000;  // measured earlier, stored later
  v.answers = {production};
  ASSERT_TRUE(store_->InsertVerification(v).ok());
  v.camera_id = "cam-2";
  ASSERT_TRUE(store_->InsertVerification(v).ok());
  v.camera_id = "cam-9";
  EXPECT_EQ(store_->InsertVerification(v).status().code(), Code::kNotFound);

  auto all = store_->ListVerifications("cam-1", 0, 100);
  ASSERT_TRUE(all.ok()) << all.status().ToString();
  ASSERT_EQ(all->size(), 2u);
  EXPECT_EQ((*all)[0].measured_at_us, 1'000'000);
  const Verification& back = (*all)[1];
  EXPECT_EQ(back.id, *first);
  EXPECT_EQ(back.measured.z_mm, 480.25);
  EXPECT_EQ(back.measured.lux, 210);
  EXPECT_EQ(back.true_z_mm, 470.5);
  EXPECT_EQ(back.true_x_mm, std::optional<double>(1.25));
  EXPECT_FALSE(back.true_y_mm);
  EXPECT_GT(back.received_at_unix, 0);
  ASSERT_EQ(back.answers.size(), 2u);
  EXPECT_EQ(back.answers[0].alias, "production");
  EXPECT_TRUE(back.answers[0].answered);
  EXPECT_EQ(back.answers[0].z_mm, 471.0);
  EXPECT_TRUE(back.answers[0].has_interval);
  EXPECT_EQ(back.answers[0].z_hi_mm, 476);
  EXPECT_EQ(back.answers[1].version, 4);
  EXPECT_FALSE(back.answers[1].answered);
  EXPECT_EQ(back.answers[1].refusal, "lux 210\tis outside\nthe trained \\N span");

  auto since = store_->ListVerifications("cam-1", 1'500'000, 100);
  ASSERT_TRUE(since.ok());
  ASSERT_EQ(since->size(), 1u);
  EXPECT_EQ((*since)[0].id, *first);
  auto oldest = store_->ListVerifications("cam-1", 0, 1);
  ASSERT_EQ(oldest->size(), 1u);
  EXPECT_EQ((*oldest)[0].measured_at_us, 1'000'000);
  // The latest ones, still oldest first, with their answers.
  auto latest = store_->ListVerifications("cam-1", 0, 1, true);
  ASSERT_EQ(latest->size(), 1u);
  EXPECT_EQ((*latest)[0].id, *first);
  EXPECT_EQ((*latest)[0].answers.size(), 2u);
  EXPECT_EQ(store_->ListVerifications("cam-1", 0, 5, true)->front().measured_at_us,
            1'000'000);

  ASSERT_TRUE(store_->DeleteCamera("cam-1").ok());
  EXPECT_EQ(CountRows("verifications"), 1);
  EXPECT_EQ(CountRows("verification_answers"), 1);
}

TEST_P(StoreTest, MigrationsAreIdempotentAcrossReopen) {
  AddCamera("cam-1");
  Reopen();
  Reopen();
  EXPECT_EQ(*store_->AppliedSchemaVersion(), store_->SchemaVersion());
  EXPECT_TRUE(store_->GetCamera("cam-1").ok());
}

TEST_P(StoreTest, VisionConfigAndDetectionStatsRoundTrip) {
  Camera c;
  c.id = "cam-v";
  c.vision =
      VisionConfig{{812.5, 810, 320, 240, {-0.1, 0.01, 0.001, 0.002, 0.003}, 640, 480},
                   {"DICT_APRILTAG_36h11", {3, 7}, 55}};
  ASSERT_TRUE(store_->CreateCamera(c).ok());
  auto samples = Acteck();
  samples[2].detection = DetectionStats{5, 3, 2, 0.1, 0.2, 0.3, 0.25, 0.6, 1};
  ASSERT_TRUE(store_->InsertRun("cam-v", {}, samples).ok());
  Reopen();
  auto got = store_->GetCamera("cam-v");
  ASSERT_TRUE(got.ok() && got->vision);
  EXPECT_EQ(got->vision->intrinsics.fx, 812.5);
  EXPECT_EQ(got->vision->intrinsics.Coefficient(4), 0.003);
  EXPECT_EQ(got->vision->intrinsics.height, 480);
  EXPECT_EQ(got->vision->marker.dictionary, "DICT_APRILTAG_36h11");
  EXPECT_EQ(got->vision->marker.ids, (std::vector<int>{3, 7}));
  EXPECT_EQ(got->vision->marker.side_mm, 55);
  auto set = store_->LoadTrainingSet("cam-v", {});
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
  ASSERT_TRUE(store_->InsertRun("cam-1", {}, samples).ok());
  Reopen();
  auto set = store_->LoadTrainingSet("cam-1", {});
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
  EXPECT_FALSE(*store_->CurrentExtrinsics("cam-1"));
  Extrinsics e;
  e.transform.rotation =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  e.transform.translation_mm = {1.5, -2.25, 300.125};
  e.source = "pairs";
  e.pairs = 12;
  e.rms_mm = 0.07;
  e.max_residual_mm = 0.15;
  auto first = store_->SetExtrinsics("cam-1", e, "op-1");
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  ASSERT_TRUE(*first);
  EXPECT_GT((*first)->id, 0);
  Extrinsics moved = e;
  moved.transform.translation_mm.x() = 10;
  moved.source = "matrix";
  auto second = store_->SetExtrinsics("cam-1", moved, "op-2");
  ASSERT_TRUE(second.ok());
  ASSERT_TRUE(store_->SetExtrinsics("cam-1", std::nullopt, "op-3").ok());  // clear
  ASSERT_TRUE(store_->SetExtrinsics("cam-2", e, "op-1").ok());
  EXPECT_EQ(store_->SetExtrinsics("cam-9", e, "op-1").status().code(), Code::kNotFound);

  Reopen();
  EXPECT_FALSE(*store_->CurrentExtrinsics("cam-1"));  // cleared
  auto all = store_->AllCurrentExtrinsics();
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 1u);
  EXPECT_EQ((*all)[0].first, "cam-2");
  // Undo the clear: the matrix is back; undo that: the fit; then nothing.
  auto back = store_->RollbackExtrinsics("cam-1");
  ASSERT_TRUE(back.ok() && *back) << back.status().ToString();
  EXPECT_EQ((*back)->id, (*second)->id);
  EXPECT_EQ((*back)->transform.translation_mm.x(), 10);
  back = store_->RollbackExtrinsics("cam-1");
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
  back = store_->RollbackExtrinsics("cam-1");
  ASSERT_TRUE(back.ok());
  EXPECT_FALSE(*back);
  EXPECT_EQ(store_->RollbackExtrinsics("cam-1").status().code(),
            Code::kFailedPrecondition);

  auto history = store_->ExtrinsicsHistory("cam-1");
  ASSERT_TRUE(history.ok());
  ASSERT_EQ(history->size(), 3u);
  EXPECT_TRUE((*history)[2].cleared);
  EXPECT_EQ((*history)[2].extrinsics.set_by, "op-3");
  for (const auto& c : *history) EXPECT_TRUE(c.rolled_back);

  ASSERT_TRUE(store_->DeleteCamera("cam-1").ok());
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
  ASSERT_TRUE(store_->CreateCamera(c).ok());
  Camera rational = c;
  rational.id = "rational";
  rational.vision->intrinsics = {800, 800, 320, 240, {}, 640, 480};
  for (int i = 0; i < 14; ++i)
    rational.vision->intrinsics.distortion.push_back(0.001 * i);
  ASSERT_TRUE(store_->CreateCamera(rational).ok());
  Reopen();
  auto got = store_->GetCamera("fisheye");
  ASSERT_TRUE(got.ok() && got->vision) << got.status().ToString();
  EXPECT_EQ(got->vision->intrinsics.model, DistortionModel::kFisheye);
  EXPECT_EQ(got->vision->intrinsics.distortion, c.vision->intrinsics.distortion);
  EXPECT_FALSE(got->vision->intrinsics.HasImageSize());
  EXPECT_EQ(store_->GetCamera("rational")->vision->intrinsics.distortion,
            rational.vision->intrinsics.distortion);

  auto sized = store_->SetImageSizeIfUnset("fisheye", 1280, 720);
  ASSERT_TRUE(sized.ok()) << sized.status().ToString();
  EXPECT_EQ(sized->vision->intrinsics.width, 1280);
  EXPECT_EQ(store_->SetImageSizeIfUnset("fisheye", 640, 360)->vision->intrinsics.width,
            1280);  // a size once set stays
  EXPECT_EQ(store_->SetImageSizeIfUnset("rational", 1280, 960)->vision->intrinsics.width,
            640);
  EXPECT_EQ(store_->SetImageSizeIfUnset("ghost", 640, 480).status().code(),
            Code::kNotFound);
}

// A database written by the first schema version opens with everything in it kept.
TEST_P(StoreTest, MigratesAFirstVersionDatabase) {
  if (postgres()) GTEST_SKIP() << "PostgreSQL starts at the current schema";
  store_.reset();
  std::filesystem::remove(where_);
  sqlite3* db = nullptr;
  sqlite3_open(where_.c_str(), &db);
  ASSERT_EQ(sqlite3_exec(db, Migrations(Dialect::kSqlite)[0], nullptr, nullptr, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(
                db,
                "INSERT INTO cameras (id, cell_id, description, boundaries_lux, "
                "min_samples_per_range, created_at) VALUES ('old', 'c', '', '165,200', "
                "8, 1); PRAGMA user_version = 1;",
                nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  Reopen();
  EXPECT_EQ(*store_->AppliedSchemaVersion(), store_->SchemaVersion());
  auto old = store_->GetCamera("old");
  ASSERT_TRUE(old.ok()) << old.status().ToString();
  EXPECT_EQ(old->boundaries_lux, (std::vector<double>{165, 200}));
  EXPECT_FALSE(old->vision);
  EXPECT_TRUE(store_->InsertRun("old", {}, Acteck()).ok());
}

// Two replicas (two stores on one database) train and move aliases of the same camera at
// the same moment: every version number is handed out once, and no alias move is lost.
TEST_P(StoreTest, TwoReplicasWritingOneCameraTakeTurns) {
  AddCamera("cam-1");
  auto run = store_->InsertRun("cam-1", {}, Acteck());
  TrainOptions options;
  options.light_ranges = *LightRanges::Make({165, 200});
  auto model = TrainModel(Acteck(), options);
  ASSERT_TRUE(model.ok());
  model->camera_id = "cam-1";
  model->run_ids = {run->id};
  model->server_build = "test";

  auto other = Store::Open(where_);
  ASSERT_TRUE(other.ok()) << other.status().ToString();
  constexpr int kEach = 15;
  std::vector<int64_t> versions[2];
  std::vector<int64_t> moved[2];
  Status failed[2];
  auto replica = [&](int r, Store& store) {
    for (int i = 0; i < kEach; ++i) {
      auto v = store.InsertModelVersion(*model);
      if (!v.ok()) {
        failed[r] = v.status();
        return;
      }
      versions[r].push_back(*v);
      auto m = store.MoveAlias("cam-1", "staging", *v);
      if (!m.ok()) {
        failed[r] = m.status();
        return;
      }
      moved[r].push_back(*v);
    }
  };
  std::thread a(replica, 0, std::ref(*store_));
  std::thread b(replica, 1, std::ref(**other));
  a.join();
  b.join();
  ASSERT_TRUE(failed[0].ok()) << failed[0].ToString();
  ASSERT_TRUE(failed[1].ok()) << failed[1].ToString();

  std::set<int64_t> all(versions[0].begin(), versions[0].end());
  all.insert(versions[1].begin(), versions[1].end());
  EXPECT_EQ(all.size(), 2u * kEach) << "a version number was handed out twice";
  EXPECT_EQ(*all.begin(), 1);
  EXPECT_EQ(*all.rbegin(), 2 * kEach);
  EXPECT_EQ(store_->ListModelVersions("cam-1")->size(), 2u * kEach);
  // Every move is in the history; the alias points where the last one did.
  Database db = Raw();
  auto moves = db.Prepare(
      "SELECT version FROM alias_moves WHERE camera_id = 'cam-1' AND name = 'staging' "
      "ORDER BY id");
  ASSERT_TRUE(moves.ok());
  std::vector<int64_t> history;
  while (moves->Step()) history.push_back(moves->Int(0));
  ASSERT_EQ(history.size(), 2u * kEach);
  auto aliases = store_->ListAliases("cam-1");
  ASSERT_TRUE(aliases.ok());
  int64_t staging = 0;
  for (const auto& a : *aliases)
    if (a.alias == "staging") staging = a.version;
  EXPECT_EQ(staging, history.back());
}

TEST_P(StoreTest, RefusesNewerSchema) {
  store_.reset();
  ASSERT_TRUE(Raw()
                  .Exec(postgres() ? "UPDATE luxpose_schema SET version = 99"
                                   : "PRAGMA user_version = 99")
                  .ok());
  auto s = Store::Open(where_);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), Code::kFailedPrecondition);
}

INSTANTIATE_TEST_SUITE_P(Engines, StoreTest,
                         ::testing::Values(Dialect::kSqlite, Dialect::kPostgres),
                         [](const auto& info) {
                           return std::string(
                               info.param == Dialect::kSqlite ? "Sqlite" : "Postgres");
                         });

}  // namespace
}  // namespace luxpose::storage
