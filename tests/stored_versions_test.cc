// What enters by the side doors cannot take the server down: an import with a
// non-finite or oversized field is refused and nothing is stored; a stored version
// that went bad (hand-edited, an old build) is quarantined, and the server still starts,
// lists and serves the rest; every trained version reads back and re-imports.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <functional>
#include <limits>

#include "client/client.h"
#include "tests/test_support.h"
#include "wire/sample.h"

namespace luxpose {
namespace {

using testing::ExpectStatus;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

v1::PredictRequest PredictOf(const std::string& camera, const Measurement& m,
                             int64_t version = 0) {
  v1::PredictRequest req;
  req.set_camera_id(camera);
  req.set_version(version);
  wire::ToProto(m, req.mutable_measurement());
  return req;
}

// Runs `sql` on the database file while no server holds it.
void Corrupt(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  char* err = nullptr;
  int rc = sqlite3_exec(h, sql.c_str(), nullptr, nullptr, &err);
  std::string message = err ? err : "";
  sqlite3_free(err);
  sqlite3_close(h);
  ASSERT_EQ(rc, SQLITE_OK) << message;
}

class StoredVersionsTest : public ::testing::Test {
 protected:
  std::string Db() const { return (dir_.path() / "luxpose.db").string(); }
  void Start() {
    client_.reset();
    server_.reset();
    server_ = std::make_unique<testing::ServerProcess>(Db());
    ASSERT_FALSE(server_->address().empty()) << "the server did not start";
    client_ = std::make_unique<Client>(ClientOptions{server_->address()});
  }
  void SetUp() override { Start(); }

  void Register(const std::string& id) {
    v1::RegisterCameraRequest reg;
    reg.mutable_camera()->set_id(id);
    reg.mutable_camera()->add_boundaries_lux(165);
    reg.mutable_camera()->add_boundaries_lux(200);
    ASSERT_TRUE(client_->RegisterCamera(reg).ok());
  }
  // Camera `id` with the real run.
  void Calibrate(const std::string& id) {
    Register(id);
    v1::RunHeader h;
    h.set_camera_id(id);
    ASSERT_TRUE(client_->UploadRun(h, testing::ActeckRun()).ok());
  }
  v1::ModelVersion Train(const std::string& id, const std::string& method = "",
                         bool activate = false) {
    v1::TrainRequest t;
    t.set_camera_id(id);
    t.set_method(method);
    t.set_activate(activate);
    auto m = client_->Train(t);
    EXPECT_TRUE(m.ok()) << method << ": " << m.status().ToString();
    return m.ok() ? *m : v1::ModelVersion();
  }
  int Versions(const std::string& id) {
    auto list = client_->ListModels(id);
    return list.ok() ? list->versions_size() : -1;
  }

  testing::TempDir dir_;
  std::unique_ptr<testing::ServerProcess> server_;
  std::unique_ptr<Client> client_;
};

using Mutation = std::function<void(v1::ModelVersion&)>;

// One non-finite number in each part of a version that the issue names.
std::vector<std::pair<std::string, Mutation>> NonFiniteFields() {
  auto fit = [](v1::ModelVersion& m) { return m.mutable_ranges(0)->mutable_fit(); };
  return {
      {"range intercept", [=](auto& m) { fit(m)->mutable_coef()->set_intercept(kNaN); }},
      {"range z2", [=](auto& m) { fit(m)->mutable_coef()->set_z2(kInf); }},
      {"range lux_z", [=](auto& m) { fit(m)->mutable_coef()->set_lux_z(-kInf); }},
      {"range lux span", [=](auto& m) { fit(m)->set_lux_max(kInf); }},
      {"range figures", [=](auto& m) { fit(m)->mutable_figures()->set_mae_mm(kNaN); }},
      {"range r2", [=](auto& m) { fit(m)->mutable_figures()->set_r2(kNaN); }},
      {"x fit",
       [=](auto& m) {
         *m.mutable_ranges(0)->mutable_x_fit() = *fit(m);
         m.mutable_ranges(0)->mutable_x_fit()->mutable_coef()->set_x(kNaN);
       }},
      {"y fit span",
       [=](auto& m) {
         *m.mutable_ranges(0)->mutable_y_fit() = *fit(m);
         m.mutable_ranges(0)->mutable_y_fit()->set_measured_z_min_mm(-kInf);
       }},
      {"simple z", [](auto& m) { m.mutable_simple()->mutable_coef()->set_z(kNaN); }},
      {"residual", [](auto& m) { m.mutable_interval()->set_abs_residuals_mm(3, kNaN); }},
      {"lateral_x residuals",
       [](auto& m) {
         auto* l = m.mutable_lateral_x();
         l->set_corrected(true);
         *l->mutable_interval() = m.interval();
         l->mutable_interval()->set_abs_residuals_mm(0, kNaN);
       }},
      {"holdout nested",
       [](auto& m) { m.mutable_holdout()->mutable_nested()->set_mae_mm(kInf); }},
      {"holdout simple",
       [](auto& m) { m.mutable_holdout()->mutable_simple()->set_rmse_mm(kNaN); }},
      {"candidate mae",
       [](auto& m) { m.mutable_candidates(0)->mutable_holdout()->set_mae_mm(kNaN); }},
      {"method nested",
       [](auto& m) { m.mutable_methods(0)->mutable_nested()->set_mae_mm(kNaN); }},
      {"score_rms", [](auto& m) { m.mutable_interval()->set_score_rms_mm(kInf); }},
      {"coverage group",
       [](auto& m) {
         m.mutable_interval()->mutable_coverage_by_depth(0)->set_mean_half_width_mm(kNaN);
       }},
      {"raw figures", [](auto& m) { m.mutable_raw()->set_reduction_pct(kNaN); }},
      {"image span", [=](auto& m) { fit(m)->set_image_x_max(kNaN); }},
      {"lux edge reach",
       [](auto& m) { m.mutable_ranges(0)->mutable_lux_low()->set_reach(-kInf); }},
      {"z edge tested",
       [](auto& m) { m.mutable_ranges(0)->mutable_z_far()->set_tested(kNaN); }},
  };
}

TEST_F(StoredVersionsTest, ImportWithANonFiniteNumberAnywhereIsRefusedAndNothingStored) {
  Calibrate("acteck");
  v1::ModelVersion sound = Train("acteck");
  ASSERT_GT(sound.candidates_size(), 0);
  ASSERT_GT(sound.methods_size(), 0);
  ASSERT_GT(sound.interval().abs_residuals_mm_size(), 3);
  ASSERT_GT(sound.interval().coverage_by_depth_size(), 0);
  Register("twin");
  for (const auto& [name, mutate] : NonFiniteFields()) {
    v1::ModelVersion bad = sound;
    mutate(bad);
    auto r = client_->ImportModel("twin", bad, /*activate=*/true);
    ASSERT_FALSE(r.ok()) << name << " was imported";
    EXPECT_EQ(r.status().code(), Code::kInvalidArgument)
        << name << ": " << r.status().ToString();
    EXPECT_LE(r.status().message().size(), 300u) << name;
  }
  EXPECT_EQ(Versions("twin"), 0);
  // The sound version imports, and the server restarts with it aliased.
  ASSERT_TRUE(client_->ImportModel("twin", sound, true).ok());
  Start();
  EXPECT_EQ(Versions("twin"), 1);
  EXPECT_TRUE(client_->Predict(PredictOf("twin", testing::ActeckRun()[7].measured)).ok());
}

TEST_F(StoredVersionsTest, ImportOfOversizedFieldsIsRefusedAtOnce) {
  Calibrate("acteck");
  v1::ModelVersion sound = Train("acteck");
  Register("twin");
  const std::string mb(1 << 20, 'x');
  std::vector<std::pair<std::string, Mutation>> cases = {
      {"120k candidates",
       [&](auto& m) {
         for (int i = 0; i < 120'000; ++i) *m.add_candidates() = sound.candidates(0);
       }},
      {"1 MB dropped_features",
       [&](auto& m) { m.mutable_ranges(0)->mutable_fit()->add_dropped_features(mb); }},
      {"1 MB server_build", [&](auto& m) { m.set_server_build(mb); }},
      {"100 kB origin camera",
       [&](auto& m) { m.mutable_origin()->set_camera_id(std::string(100'000, 'c')); }},
      {"a bad dropped feature",
       [&](auto& m) { m.mutable_ranges(0)->mutable_fit()->add_dropped_features("w"); }},
      {"all-zero residuals",
       [&](auto& m) {
         for (double& r : *m.mutable_interval()->mutable_abs_residuals_mm()) r = 0;
       }},
      {"a quarantined version", [&](auto& m) { m.set_quarantined("bad"); }},
  };
  for (const auto& [name, mutate] : cases) {
    v1::ModelVersion bad = sound;
    mutate(bad);
    auto t0 = std::chrono::steady_clock::now();
    auto r = client_->ImportModel("twin", bad, true);
    double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_FALSE(r.ok()) << name << " was imported";
    EXPECT_EQ(r.status().code(), Code::kInvalidArgument)
        << name << ": " << r.status().ToString();
    EXPECT_LE(r.status().message().size(), 300u) << name;
    EXPECT_EQ(r.status().message().find(
                  "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx"),
              std::string::npos)
        << name << " echoed its input";
    std::cerr << "  " << name << ": refused in " << seconds << " s\n";
  }
  EXPECT_EQ(Versions("twin"), 0);
}

TEST_F(StoredVersionsTest, EveryTrainedMethodReadsBackAndReimports) {
  Calibrate("acteck");
  Register("twin");
  const Measurement m = testing::ActeckRun()[7].measured;
  for (const char* method :
       {"simple", "fixed", "auto", "fixed-fallback", "fixed-shrunk"}) {
    v1::ModelVersion trained = Train("acteck", method);
    ASSERT_EQ(trained.method(), method);
    auto stored = client_->GetModel("acteck", trained.version());
    ASSERT_TRUE(stored.ok());
    EXPECT_EQ(stored->quarantined(), "") << method;
    auto imported = client_->ImportModel("twin", *stored, true);
    ASSERT_TRUE(imported.ok()) << method << ": " << imported.status().ToString();
    auto a = client_->Predict(PredictOf("acteck", m, trained.version()));
    auto b = client_->Predict(PredictOf("twin", m, imported->version()));
    ASSERT_TRUE(a.ok() && b.ok()) << method;
    EXPECT_EQ(a->z_mm(), b->z_mm()) << method;
  }
  Start();  // every version reads back sound
  auto list = client_->ListModels("twin");
  ASSERT_TRUE(list.ok());
  EXPECT_EQ(list->versions_size(), 5);
  for (const auto& v : list->versions()) EXPECT_EQ(v.quarantined(), "") << v.method();
}

TEST_F(StoredVersionsTest, ABadStoredVersionIsQuarantinedAndTheServerStillStarts) {
  Calibrate("acteck");
  Train("acteck");            // 1: production
  Train("acteck", "simple");  // 2
  ASSERT_TRUE(client_->ActivateModel("acteck", 2, "staging").ok());
  Calibrate("other");
  Train("other");
  v1::SetExtrinsicsRequest ext;
  ext.set_camera_id("other");
  for (double v : {1, 0, 0, 0, 1, 0, 0, 0, 1}) ext.mutable_transform()->add_rotation(v);
  ASSERT_TRUE(client_->SetExtrinsics(ext).ok());
  server_->Stop();
  Corrupt(Db(),
          "DROP TRIGGER IF EXISTS model_versions_immutable;"
          "DROP TRIGGER IF EXISTS range_models_immutable;"
          "UPDATE model_versions SET details = '{\"method\": 12' "
          "WHERE camera_id = 'acteck' AND version = 1;"
          "UPDATE range_models SET lux_min = 9e999 "
          "WHERE camera_id = 'acteck' AND version = 2;"
          "UPDATE camera_extrinsics SET tx_mm = 9e999 WHERE camera_id = 'other';");
  Start();

  auto list = client_->ListModels("acteck");
  ASSERT_TRUE(list.ok()) << list.status().ToString();
  ASSERT_EQ(list->versions_size(), 2);
  EXPECT_NE(list->versions(0).quarantined().find("malformed details"), std::string::npos)
      << list->versions(0).quarantined();
  EXPECT_NE(list->versions(1).quarantined().find("fails its checks"), std::string::npos)
      << list->versions(1).quarantined();
  auto shown = client_->GetModel("acteck", 1);
  ASSERT_TRUE(shown.ok());
  EXPECT_FALSE(shown->quarantined().empty());

  const Measurement m = testing::ActeckRun()[7].measured;
  auto refused = client_->Predict(PredictOf("acteck", m));
  ExpectStatus(refused.status(), Code::kFailedPrecondition, "quarantined");
  ExpectStatus(client_->Predict(PredictOf("acteck", m, 2)).status(),
               Code::kFailedPrecondition, "quarantined");
  ExpectStatus(client_->ActivateModel("acteck", 2).status(), Code::kFailedPrecondition,
               "quarantined");
  // The sound camera serves; its extrinsics, gone bad, are not put in force.
  auto other = client_->Predict(PredictOf("other", m));
  ASSERT_TRUE(other.ok()) << other.status().ToString();
  EXPECT_FALSE(other->has_robot_x_mm());
  EXPECT_NE(server_->Log().find("stored extrinsics"), std::string::npos);

  // A new version heals the camera.
  v1::ModelVersion v3 = Train("acteck", "", /*activate=*/true);
  EXPECT_EQ(v3.version(), 3);
  EXPECT_TRUE(client_->Predict(PredictOf("acteck", m)).ok());

  std::string metrics = testing::HttpGet(server_->metrics_port(), "/metrics");
  EXPECT_NE(
      metrics.find("luxpose_version_quarantined{camera=\"acteck\",version=\"1\"} 1"),
      std::string::npos)
      << metrics.substr(0, 400);
  EXPECT_NE(server_->Log().find("quarantined"), std::string::npos);

  auto shown_cli = testing::RunCtl(server_->address(), {"models", "show", "acteck", "1"});
  EXPECT_NE(shown_cli.out.find("quarantined"), std::string::npos) << shown_cli.out;
}

}  // namespace
}  // namespace luxpose
