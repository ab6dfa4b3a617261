// Live verification on a real server: every aliased version answers a measurement of
// known truth, the verification is stored (not as training data), and drift compares
// each version's live error with what its training promised.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "client/client.h"
#include "tests/test_support.h"
#include "wire/sample.h"

namespace luxpose {
namespace {

using nlohmann::json;

using testing::ExpectStatus;

v1::VerifyRequest VerifyOf(const Sample& s, double offset_mm = 0) {
  v1::VerifyRequest req;
  req.set_camera_id("cam");
  wire::ToProto(s.measured, req.mutable_measurement());
  req.set_true_z_mm(s.true_z_mm + offset_mm);
  req.set_true_x_mm(s.true_x_mm);
  return req;
}

class MonitoringTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ =
        std::make_unique<testing::ServerProcess>((dir_.path() / "luxpose.db").string());
    ASSERT_FALSE(server_->address().empty());
    client_ = std::make_unique<Client>(ClientOptions{server_->address()});
    v1::RegisterCameraRequest reg;
    reg.mutable_camera()->set_id("cam");
    for (double b : {165.0, 200.0}) reg.mutable_camera()->add_boundaries_lux(b);
    ASSERT_TRUE(client_->RegisterCamera(reg).ok());
  }
  // Version 1 (published method, production) and version 2 (one range, as shadow).
  void TrainTwo() {
    v1::RunHeader h;
    h.set_camera_id("cam");
    ASSERT_TRUE(client_->UploadRun(h, testing::ActeckRun()).ok());
    v1::TrainRequest t;
    t.set_camera_id("cam");
    t.set_method("fixed");
    for (const char* f : {"x", "y", "z", "lux"}) t.add_features(f);
    ASSERT_TRUE(client_->Train(t).ok());
    t.set_method("simple");
    ASSERT_TRUE(client_->Train(t).ok());
    ASSERT_TRUE(client_->ActivateModel("cam", 2, "shadow").ok());
  }

  testing::TempDir dir_;
  std::unique_ptr<testing::ServerProcess> server_;
  std::unique_ptr<Client> client_;
};

TEST_F(MonitoringTest, EveryAliasAnswersAndTheVerificationIsStored) {
  ASSERT_NO_FATAL_FAILURE(TrainTwo());
  const Sample s = testing::ActeckRun()[20];
  auto r = client_->Verify(VerifyOf(s));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GT(r->verification_id(), 0);
  EXPECT_GT(r->measured_at_us(), 0);
  ASSERT_EQ(r->answers_size(), 2);
  for (const auto& a : r->answers()) {
    // Each answer is exactly what Predict with that alias answers.
    v1::PredictRequest p;
    p.set_camera_id("cam");
    p.set_alias(a.alias());
    *p.mutable_measurement() = VerifyOf(s).measurement();
    auto predicted = client_->Predict(p);
    ASSERT_TRUE(predicted.ok());
    ASSERT_TRUE(a.answered()) << a.refusal();
    EXPECT_EQ(a.version(), a.alias() == "production" ? 1 : 2);
    EXPECT_DOUBLE_EQ(a.prediction().z_mm(), predicted->z_mm());
    EXPECT_DOUBLE_EQ(a.z_error_mm(), predicted->z_mm() - s.true_z_mm);
    EXPECT_EQ(a.covered(),
              predicted->z_lo_mm() <= s.true_z_mm && s.true_z_mm <= predicted->z_hi_mm());
    ASSERT_TRUE(a.has_x_error_mm());
    EXPECT_FALSE(a.has_y_error_mm());
  }
  // Never training data: the runs are as they were.
  auto runs = client_->ListRuns("cam");
  ASSERT_TRUE(runs.ok());
  ASSERT_EQ(runs->runs_size(), 1);
  EXPECT_EQ(runs->runs(0).samples(), 41);
  // Stored: it survives a restart.
  server_.reset();
  server_ =
      std::make_unique<testing::ServerProcess>((dir_.path() / "luxpose.db").string());
  client_ = std::make_unique<Client>(ClientOptions{server_->address()});
  auto drift = client_->Drift("cam");
  ASSERT_TRUE(drift.ok()) << drift.status().ToString();
  EXPECT_EQ(drift->verifications(), 1);
  ASSERT_EQ(drift->versions_size(), 2);
  EXPECT_EQ(drift->versions(1).alias(), "shadow");
}

// A camera that drifted after calibration: the truth moved 15 mm. Drift shows the live
// error against what training promised; before the move, live matches the promise.
TEST_F(MonitoringTest, DriftComparesLiveErrorWithThePromise) {
  ASSERT_NO_FATAL_FAILURE(TrainTwo());
  const auto run = testing::ActeckRun();
  double abs_sum = 0;
  for (const Sample& s : run) {
    auto r = client_->Verify(VerifyOf(s, 15));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    abs_sum += std::abs(r->answers(0).z_error_mm());
  }
  auto drift = client_->Drift("cam");
  ASSERT_TRUE(drift.ok());
  ASSERT_EQ(drift->versions_size(), 2);
  const auto& production = drift->versions(0);
  auto model = client_->GetModel("cam", 1);
  ASSERT_TRUE(model.ok());
  EXPECT_EQ(production.version(), 1);
  EXPECT_EQ(production.verifications(), 41);
  EXPECT_EQ(production.answered(), 41);
  EXPECT_NEAR(production.live_mae_mm(), abs_sum / 41, 1e-9);
  EXPECT_DOUBLE_EQ(production.nested_mae_mm(), model->holdout().nested().mae_mm());
  EXPECT_GT(production.live_to_nested(), 1.5);
  EXPECT_LT(production.live_coverage(), 0.8);
  EXPECT_EQ(production.outside_lux(), 0);
  EXPECT_DOUBLE_EQ(production.trained_lux_min(), production.lux_min());
  std::printf(
      "drifted 15 mm: live MAE %.2f mm against nested %.2f mm (%.1fx), coverage "
      "%.0f%%\n",
      production.live_mae_mm(), production.nested_mae_mm(), production.live_to_nested(),
      100 * production.live_coverage());
  // --since leaves out what came before.
  EXPECT_EQ(client_->Drift("cam", 4'000'000'000)->verifications(), 0);
}

TEST_F(MonitoringTest, BadVerificationsAreRefusedAndStoreNothing) {
  const Sample s = testing::ActeckRun()[0];
  ExpectStatus(client_->Verify(VerifyOf(s)).status(), Code::kFailedPrecondition,
               "no live version to verify");
  ASSERT_NO_FATAL_FAILURE(TrainTwo());
  auto bad = VerifyOf(s);
  bad.set_true_z_mm(NAN);
  ExpectStatus(client_->Verify(bad).status(), Code::kInvalidArgument, "finite");
  bad = VerifyOf(s);
  bad.mutable_measurement()->set_lux(-5);
  ExpectStatus(client_->Verify(bad).status(), Code::kInvalidArgument, "lux");
  bad = VerifyOf(s);
  bad.set_confidence(2);
  ExpectStatus(client_->Verify(bad).status(), Code::kInvalidArgument, "(0, 1)");
  bad = VerifyOf(s);
  bad.set_timestamp_us(-1);
  ExpectStatus(client_->Verify(bad).status(), Code::kInvalidArgument, "timestamp_us");
  bad = VerifyOf(s);
  bad.set_camera_id("nope");
  ExpectStatus(client_->Verify(bad).status(), Code::kNotFound, "nope");
  ExpectStatus(client_->Drift("nope").status(), Code::kNotFound, "nope");
  EXPECT_EQ(client_->Drift("cam")->verifications(), 0);

  // Outside the trained span: each version's refusal is recorded, not an error.
  auto far = VerifyOf(s);
  far.mutable_measurement()->set_lux(5000);
  auto r = client_->Verify(far);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  for (const auto& a : r->answers()) {
    EXPECT_FALSE(a.answered());
    EXPECT_NE(a.refusal().find("lux"), std::string::npos) << a.refusal();
  }
  auto drift = client_->Drift("cam");
  EXPECT_EQ(drift->verifications(), 1);
  EXPECT_EQ(drift->versions(0).answered(), 0);
  EXPECT_EQ(drift->versions(0).outside_lux(), 1);
  EXPECT_TRUE(std::isnan(drift->versions(0).live_mae_mm()));
}

// The CLI: verify one measurement or a CSV, then drift, in text and JSON.
TEST_F(MonitoringTest, VerifyAndDriftThroughTheCli) {
  ASSERT_NO_FATAL_FAILURE(TrainTwo());
  const std::string run = testing::DataPath("acteck_cw760.csv");
  auto one = testing::RunCtl(
      server_->address(), {"verify", "cam", "--x", "-13.2", "--y", "23.6", "--z", "322.8",
                           "--lux", "250", "--true-z", "250", "--json"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  json j = json::parse(one.out);
  ASSERT_EQ(j["answers"].size(), 2u);
  EXPECT_EQ(j["answers"][0]["alias"], "production");
  EXPECT_TRUE(j["answers"][0]["z_error_mm"].is_number());
  auto many = testing::RunCtl(server_->address(), {"verify", "cam", "--csv", run});
  ASSERT_EQ(many.exit_code, 0) << many.err;
  EXPECT_NE(many.out.find("production (version 1): z "), std::string::npos) << many.out;
  // It ends with a summary: the count, and per alias answered, live MAE and refused.
  EXPECT_NE(many.out.find("summary: 41 verifications\n  production (v1): "),
            std::string::npos)
      << many.out;
  EXPECT_NE(many.out.find("answered, live MAE "), std::string::npos) << many.out;
  auto many_json =
      testing::RunCtl(server_->address(), {"verify", "cam", "--csv", run, "--json"});
  ASSERT_EQ(many_json.exit_code, 0) << many_json.err;
  json summary = json::parse(many_json.out)["summary"];
  EXPECT_EQ(summary["count"], 41);
  const json& production = summary["by_alias"]["production"];
  EXPECT_EQ(production["version"], 1);
  EXPECT_EQ(production["answered"].get<int>() + production["refused"].get<int>(), 41);
  EXPECT_TRUE(production["live_mae_mm"].is_number());
  EXPECT_TRUE(production["refused_by_reason"].is_object());
  auto drift = testing::RunCtl(server_->address(), {"drift", "cam", "--json"});
  ASSERT_EQ(drift.exit_code, 0) << drift.err;
  j = json::parse(drift.out);
  ASSERT_EQ(j["versions"].size(), 2u);
  for (const char* key : {"version", "alias", "verifications", "live_mae_mm",
                          "nested_mae_mm", "live_to_nested", "live_coverage", "lux_span",
                          "z_span_mm", "trained_lux_span", "trained_z_span_mm"}) {
    EXPECT_TRUE(j["versions"][0].contains(key)) << key;
  }
  EXPECT_EQ(j["versions"][0]["verifications"], 83);
  auto text =
      testing::RunCtl(server_->address(), {"drift", "cam", "--since", "2026-01-01"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("version 1 (production): 83 verifications"), std::string::npos)
      << text.out;
  auto bad =
      testing::RunCtl(server_->address(), {"drift", "cam", "--since", "yesterday"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("accepted e.g."), std::string::npos) << bad.err;
  auto both =
      testing::RunCtl(server_->address(), {"verify", "cam", "--csv", run, "--x", "1"});
  EXPECT_NE(both.exit_code, 0);

  // The shadow is promoted to production, in production's history: rollback undoes it.
  auto promote = testing::RunCtl(server_->address(),
                                 {"models", "promote", "cam", "--from", "shadow"});
  ASSERT_EQ(promote.exit_code, 0) << promote.err;
  EXPECT_EQ(client_->GetCamera("cam")->serving_version(), 2);
  auto back = testing::RunCtl(server_->address(), {"models", "rollback", "cam"});
  ASSERT_EQ(back.exit_code, 0) << back.err;
  EXPECT_EQ(client_->GetCamera("cam")->serving_version(), 1);
  auto none =
      testing::RunCtl(server_->address(), {"models", "promote", "cam", "--from", "beta"});
  EXPECT_NE(none.exit_code, 0);
  EXPECT_NE(none.err.find("no alias 'beta'"), std::string::npos) << none.err;
}

// Shadow against production on the same verifications: each side's MAE is its own
// live error, the paired difference is theirs, and a verdict comes with its interval.
TEST_F(MonitoringTest, CompareJudgesShadowAgainstProductionOnTheSamePairs) {
  ASSERT_NO_FATAL_FAILURE(TrainTwo());
  for (const Sample& s : testing::ActeckRun())
    ASSERT_TRUE(client_->Verify(VerifyOf(s)).ok());
  auto drift = client_->Drift("cam");
  ASSERT_TRUE(drift.ok());
  v1::CompareRequest req;
  req.set_camera_id("cam");
  auto c = client_->Compare(req);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->baseline().alias(), "production");
  EXPECT_EQ(c->candidate().alias(), "shadow");
  EXPECT_EQ(c->baseline().version(), 1);
  EXPECT_EQ(c->candidate().version(), 2);
  EXPECT_EQ(c->verifications(), 41);
  EXPECT_EQ(c->pairs(), 41);
  EXPECT_NEAR(c->baseline().mae_mm(), drift->versions(0).live_mae_mm(), 1e-9);
  EXPECT_NEAR(c->candidate().mae_mm(), drift->versions(1).live_mae_mm(), 1e-9);
  EXPECT_NEAR(c->mean_difference_mm(), c->candidate().mae_mm() - c->baseline().mae_mm(),
              1e-9);
  EXPECT_DOUBLE_EQ(c->baseline().nested_mae_mm(), drift->versions(0).nested_mae_mm());
  EXPECT_GT(c->difference_se_mm(), 0);
  EXPECT_LT(c->difference_lo_mm(), c->mean_difference_mm());
  EXPECT_GT(c->difference_hi_mm(), c->mean_difference_mm());
  EXPECT_EQ(c->candidate_closer() + c->baseline_closer() + c->ties(), 41);
  const auto expected = c->difference_hi_mm() < 0   ? v1::COMPARE_VERDICT_CANDIDATE_BETTER
                        : c->difference_lo_mm() > 0 ? v1::COMPARE_VERDICT_BASELINE_BETTER
                                                    : v1::COMPARE_VERDICT_UNDECIDED;
  EXPECT_EQ(c->verdict(), expected);
  std::printf(
      "shadow (one range) - production (published): %+.3f mm, 95%% [%+.3f, %+.3f]\n",
      c->mean_difference_mm(), c->difference_lo_mm(), c->difference_hi_mm());
  // The report carries the history: each version's answer to each verification.
  auto report = client_->GetReport("cam", 1);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  ASSERT_EQ(report->verifications_size(), 82);
  EXPECT_EQ(report->verifications(0).version(), 1);
  EXPECT_EQ(report->verifications(1).alias(), "shadow");
  EXPECT_LE(report->verifications(0).measured_at_us(),
            report->verifications(81).measured_at_us());
  // Swapped, the difference changes sign.
  req.set_alias("production");
  req.set_baseline_alias("shadow");
  EXPECT_NEAR(client_->Compare(req)->mean_difference_mm(), -c->mean_difference_mm(),
              1e-9);

  req.set_alias("beta");
  ExpectStatus(client_->Compare(req).status(), Code::kFailedPrecondition,
               "alias 'beta' of camera 'cam' points at no version");
  req.set_alias("");
  req.set_since_unix(std::numeric_limits<int64_t>::max());
  ExpectStatus(client_->Compare(req).status(), Code::kInvalidArgument, "since_unix");
  ExpectStatus(client_->Drift("cam", std::numeric_limits<int64_t>::max()).status(),
               Code::kInvalidArgument, "since_unix");

  auto cli = testing::RunCtl(server_->address(), {"models", "compare", "cam", "--json"});
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  json j = json::parse(cli.out);
  EXPECT_EQ(j["pairs"], 41);
  EXPECT_EQ(j["candidate"]["alias"], "shadow");
  EXPECT_TRUE(j["difference_95_mm"].is_array());
  EXPECT_TRUE(j["verdict"].is_string());
  auto text = testing::RunCtl(server_->address(), {"models", "compare", "cam"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("41 pairs answered by both"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("verdict: "), std::string::npos) << text.out;
}

// Verifications become training data only when an operator copies them into a run.
TEST_F(MonitoringTest, RunFromVerificationsCopiesThemIntoARun) {
  ASSERT_NO_FATAL_FAILURE(TrainTwo());
  const auto run = testing::ActeckRun();
  for (size_t i = 0; i < 10; ++i) {
    auto req = VerifyOf(run[i]);
    req.set_timestamp_us(1'700'000'000'000'000 + static_cast<int64_t>(i) * 1'000'000);
    ASSERT_TRUE(client_->Verify(req).ok());
  }
  v1::RunFromVerificationsRequest req;
  req.set_camera_id("cam");
  req.set_since_unix(1'700'000'005);  // the last five
  req.set_idempotency_key("copy-1");
  auto r = client_->RunFromVerifications(req);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->accepted(), 5);
  auto runs = client_->ListRuns("cam");
  ASSERT_TRUE(runs.ok());
  ASSERT_EQ(runs->runs_size(), 2);
  const v1::Run& copied = runs->runs(1);
  EXPECT_EQ(copied.id(), r->run_id());
  EXPECT_EQ(copied.samples(), 5);
  EXPECT_EQ(copied.source_file(), "verifications");
  EXPECT_EQ(copied.note(), "from verifications");
  double lux_min = run[5].measured.lux;
  for (size_t i = 5; i < 10; ++i) lux_min = std::min(lux_min, run[i].measured.lux);
  EXPECT_DOUBLE_EQ(copied.lux_min(), lux_min);
  // Sent again with its key: the same run, nothing stored twice.
  auto again = client_->RunFromVerifications(req);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->replayed());
  EXPECT_EQ(again->run_id(), r->run_id());
  EXPECT_EQ(client_->ListRuns("cam")->runs_size(), 2);

  req.set_idempotency_key("");
  req.set_since_unix(1'800'000'000);
  ExpectStatus(client_->RunFromVerifications(req).status(), Code::kFailedPrecondition,
               "no verifications since then");
  EXPECT_EQ(client_->ListRuns("cam")->runs_size(), 2);

  auto cli = testing::RunCtl(server_->address(), {"runs", "from-verifications", "cam",
                                                  "--note", "fixture", "--json"});
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  json j = json::parse(cli.out);
  EXPECT_EQ(j["accepted"], 10);
  auto list = testing::RunCtl(server_->address(), {"runs", "cam"});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("fixture"), std::string::npos) << list.out;
  // The copied run trains like any other.
  v1::TrainRequest t;
  t.set_camera_id("cam");
  t.add_run_ids(j["run_id"].get<int64_t>());
  t.set_method("simple");
  auto trained = client_->Train(t);
  EXPECT_TRUE(trained.ok()) << trained.status().ToString();
}

}  // namespace
}  // namespace luxpose
