// Model versions and verifications in the store, on SQLite and PostgreSQL: round trips,
// immutability, and two replicas writing one camera at once.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "model/trainer.h"
#include "storage/database.h"
#include "storage/storage_test_support.h"
#include "storage/store.h"

namespace luxpose::storage {
namespace {

TEST_P(StoreTest, ModelVersionsRoundTripAndAreImmutable) {
  AddCamera("cam-1");
  auto run = store_->runs().Insert("cam-1", {}, Acteck());
  TrainOptions options;
  options.light_ranges = *LightRanges::Make({165, 200});
  // Fixed ranges with z² and lux·z: every stored part of a version is exercised.
  options.method = Method::kFixed;
  options.features = FeatureSet(true, true);
  auto model = TrainModel(store_->runs().LoadTrainingSet("cam-1", {})->samples, options);
  ASSERT_TRUE(model.ok());
  model->camera_id = "cam-1";
  model->run_ids = {run->id};
  model->trained_at_unix = 1700000000;
  model->server_build = "test";
  model->methods[0].not_compared = "judged on 31 of the 41 stops the others were";
  auto v1 = store_->versions().Insert(*model);
  auto v2 = store_->versions().Insert(*model);
  ASSERT_TRUE(v1.ok()) << v1.status().ToString();
  EXPECT_EQ(*v1, 1);
  EXPECT_EQ(*v2, 2);

  Reopen();
  auto got = store_->versions().Get("cam-1", 1);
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
  auto listed = store_->versions().List("cam-1");
  ASSERT_TRUE(listed.ok() && !listed->empty());
  EXPECT_EQ(listed->back().version, 2);
  EXPECT_EQ(store_->versions().List("cam-1")->size(), 2u);
  EXPECT_EQ(store_->versions().Get("cam-1", 9).status().code(), Code::kNotFound);

  Status update = Raw().Exec("UPDATE range_models SET intercept = 0");
  EXPECT_FALSE(update.ok());
  EXPECT_NE(update.message().find("immutable"), std::string::npos) << update.ToString();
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
  VerifiedAnswer production{"production", 3,    true, "",  1.0,   -2.0,
                            471.0,        true, 466,  476, false, ""};
  // A refusal with what COPY's text format must escape.
  VerifiedAnswer shadow{.alias = "shadow",
                        .version = 4,
                        .answered = false,
                        .refusal = "lux 210\tis outside\nthe trained \\N span",
                        .refusal_reason = ""};
  v.answers = {production, shadow};
  auto first = store_->verifications().Insert(v);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  v.measured_at_us = 1'000'000;  // measured earlier, stored later
  v.answers = {production};
  ASSERT_TRUE(store_->verifications().Insert(v).ok());
  v.camera_id = "cam-2";
  ASSERT_TRUE(store_->verifications().Insert(v).ok());
  v.camera_id = "cam-9";
  EXPECT_EQ(store_->verifications().Insert(v).status().code(), Code::kNotFound);

  auto all = store_->verifications().List("cam-1", 0, 100);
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

  auto since = store_->verifications().List("cam-1", 1'500'000, 100);
  ASSERT_TRUE(since.ok());
  ASSERT_EQ(since->size(), 1u);
  EXPECT_EQ((*since)[0].id, *first);
  auto oldest = store_->verifications().List("cam-1", 0, 1);
  ASSERT_EQ(oldest->size(), 1u);
  EXPECT_EQ((*oldest)[0].measured_at_us, 1'000'000);
  // The latest ones, still oldest first, with their answers.
  auto latest = store_->verifications().List("cam-1", 0, 1, true);
  ASSERT_EQ(latest->size(), 1u);
  EXPECT_EQ((*latest)[0].id, *first);
  EXPECT_EQ((*latest)[0].answers.size(), 2u);
  EXPECT_EQ(store_->verifications().List("cam-1", 0, 5, true)->front().measured_at_us,
            1'000'000);

  ASSERT_TRUE(store_->cameras().Delete("cam-1").ok());
  EXPECT_EQ(CountRows("verifications"), 1);
  EXPECT_EQ(CountRows("verification_answers"), 1);
}

// Two replicas (two stores on one database) train and move aliases of the same camera at
// the same moment: every version number is handed out once, and no alias move is lost.
TEST_P(StoreTest, TwoReplicasWritingOneCameraTakeTurns) {
  AddCamera("cam-1");
  auto run = store_->runs().Insert("cam-1", {}, Acteck());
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
      auto v = store.versions().Insert(*model);
      if (!v.ok()) {
        failed[r] = v.status();
        return;
      }
      versions[r].push_back(*v);
      auto m = store.versions().MoveAlias("cam-1", "staging", *v);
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
  EXPECT_EQ(store_->versions().List("cam-1")->size(), 2u * kEach);
  // Every move is in the history; the alias points where the last one did.
  Database db = Raw();
  auto moves = db.Prepare(
      "SELECT version FROM alias_moves WHERE camera_id = 'cam-1' AND name = 'staging' "
      "ORDER BY id");
  ASSERT_TRUE(moves.ok());
  std::vector<int64_t> history;
  while (moves->Step()) history.push_back(moves->Int(0));
  ASSERT_EQ(history.size(), 2u * kEach);
  auto aliases = store_->versions().ListAliases("cam-1");
  ASSERT_TRUE(aliases.ok());
  int64_t staging = 0;
  for (const auto& a : *aliases)
    if (a.alias == "staging") staging = a.version;
  EXPECT_EQ(staging, history.back());
}

INSTANTIATE_TEST_SUITE_P(Engines, StoreTest,
                         ::testing::Values(Dialect::kSqlite, Dialect::kPostgres),
                         EngineName);

}  // namespace
}  // namespace luxpose::storage
