// Model versions and aliases on a real server: production, activation, rollback,
// deletion, export and import, WatchModels, and the hot swap under load.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <thread>

#include "client/client.h"
#include "tests/test_support.h"
#include "wire/sample.h"

namespace luxpose {
namespace {

using nlohmann::json;

using testing::ExpectStatus;

v1::PredictRequest PredictOf(const std::string& camera, const Measurement& m,
                             int64_t version = 0, const std::string& alias = "") {
  v1::PredictRequest req;
  req.set_camera_id(camera);
  req.set_version(version);
  req.set_alias(alias);
  wire::ToProto(m, req.mutable_measurement());
  return req;
}

class ModelsTest : public ::testing::Test {
 protected:
  void Start() {
    client_.reset();
    server_.reset();
    server_ =
        std::make_unique<testing::ServerProcess>((dir_.path() / "luxpose.db").string());
    ASSERT_FALSE(server_->address().empty());
    client_ = std::make_unique<Client>(ClientOptions{server_->address()});
  }
  void SetUp() override { Start(); }

  // Camera "acteck" in `cell` with the real run and versions trained with each of
  // `boundaries` in turn (none activated but the first, which is production by itself).
  void Calibrate(const std::vector<std::vector<double>>& boundaries,
                 const std::string& id = "acteck", const std::string& cell = "cell-1") {
    v1::RegisterCameraRequest reg;
    reg.mutable_camera()->set_id(id);
    reg.mutable_camera()->set_cell_id(cell);
    ASSERT_TRUE(client_->RegisterCamera(reg).ok());
    v1::RunHeader h;
    h.set_camera_id(id);
    ASSERT_TRUE(client_->UploadRun(h, testing::ActeckRun()).ok());
    for (const auto& b : boundaries) {
      v1::TrainRequest t;
      t.set_camera_id(id);
      t.set_method("fixed");  // the published method: the camera's ranges
      for (const char* f : {"x", "y", "z", "lux"}) t.add_features(f);
      for (double v : b) t.mutable_boundaries()->add_boundaries_lux(v);
      if (b.empty()) t.mutable_boundaries();
      auto m = client_->Train(t);
      ASSERT_TRUE(m.ok()) << m.status().ToString();
    }
  }

  int64_t Production(const std::string& id = "acteck") {
    auto c = client_->GetCamera(id);
    return c.ok() ? c->serving_version() : -1;
  }

  testing::TempDir dir_;
  std::unique_ptr<testing::ServerProcess> server_;
  std::unique_ptr<Client> client_;
};

TEST_F(ModelsTest, FirstVersionIsProductionLaterOnesWhenActivated) {
  Calibrate({{165, 200}, {}, {100, 200}});
  EXPECT_EQ(Production(), 1);
  auto v = client_->ListModels("acteck");
  ASSERT_EQ(v->versions_size(), 3);
  EXPECT_EQ(v->versions(0).aliases_size(), 1);
  EXPECT_EQ(v->versions(0).aliases(0), "production");
  EXPECT_EQ(v->versions(1).features_size(), 4);

  v1::TrainRequest t;
  t.set_camera_id("acteck");
  t.set_activate(true);
  auto v4 = client_->Train(t);
  ASSERT_TRUE(v4.ok());
  EXPECT_EQ(v4->version(), 4);
  EXPECT_EQ(Production(), 4);
  EXPECT_EQ(v4->aliases(0), "production");
}

TEST_F(ModelsTest, RollbackWalksBackThroughTheMoves) {
  Calibrate({{165, 200}, {}, {100, 200}});
  ASSERT_TRUE(client_->ActivateModel("acteck", 2).ok());
  ASSERT_TRUE(client_->ActivateModel("acteck", 3).ok());
  EXPECT_EQ(Production(), 3);
  auto back = client_->RollbackModel("acteck");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->version(), 2);
  EXPECT_EQ(back->previous_version(), 3);
  EXPECT_EQ(client_->RollbackModel("acteck")->version(), 1);
  EXPECT_EQ(Production(), 1);
  ExpectStatus(client_->RollbackModel("acteck").status(), Code::kFailedPrecondition,
               "no earlier version");
  EXPECT_EQ(Production(), 1);

  // The moves survive a restart, and so does where production points.
  Start();
  EXPECT_EQ(Production(), 1);
  EXPECT_EQ(
      client_->Predict(PredictOf("acteck", testing::ActeckRun()[3].measured))->version(),
      1);
}

TEST_F(ModelsTest, OtherAliasesServeByName) {
  Calibrate({{165, 200}, {}});
  auto staged = client_->ActivateModel("acteck", 2, "staging");
  ASSERT_TRUE(staged.ok()) << staged.status().ToString();
  EXPECT_EQ(staged->previous_version(), 0);
  Measurement m = testing::ActeckRun()[5].measured;
  EXPECT_EQ(client_->Predict(PredictOf("acteck", m, 0, "staging"))->version(), 2);
  EXPECT_EQ(client_->Predict(PredictOf("acteck", m))->version(), 1);
  auto camera = client_->GetCamera("acteck");
  EXPECT_EQ(camera->aliases().at("staging"), 2);
  EXPECT_EQ(camera->aliases().at("production"), 1);
  ExpectStatus(client_->Predict(PredictOf("acteck", m, 0, "canary")).status(),
               Code::kNotFound, "no alias 'canary'");
  ExpectStatus(client_->Predict(PredictOf("acteck", m, 2, "staging")).status(),
               Code::kInvalidArgument, "not both");
  ExpectStatus(client_->ActivateModel("acteck", 9, "staging").status(), Code::kNotFound,
               "no model version 9");
  ExpectStatus(client_->ActivateModel("acteck", 2, "bad name").status(),
               Code::kInvalidArgument, "alias 'bad name'");
}

TEST_F(ModelsTest, AnAliasedVersionCannotBeDeleted) {
  Calibrate({{165, 200}, {}, {100, 200}});
  ASSERT_TRUE(client_->ActivateModel("acteck", 2, "staging").ok());
  ExpectStatus(client_->DeleteModel("acteck", 1), Code::kFailedPrecondition,
               "what production points at");
  ExpectStatus(client_->DeleteModel("acteck", 2), Code::kFailedPrecondition, "staging");
  EXPECT_TRUE(client_->DeleteModel("acteck", 3).ok());
  ExpectStatus(client_->GetModel("acteck", 3).status(), Code::kNotFound,
               "no model version 3");
  ExpectStatus(client_->DeleteModel("acteck", 3), Code::kNotFound, "no model version 3");
  // Numbers are never reused.
  v1::TrainRequest t;
  t.set_camera_id("acteck");
  EXPECT_EQ(client_->Train(t)->version(), 4);
  EXPECT_EQ(client_->ListModels("acteck")->versions_size(), 3);
}

TEST_F(ModelsTest, CamerasByCellWithTheirProductionVersions) {
  Calibrate({{165, 200}, {}}, "cam-a", "cell-1");
  Calibrate({{165, 200}}, "cam-b", "cell-2");
  ASSERT_TRUE(client_->ActivateModel("cam-a", 2).ok());
  auto cell1 = client_->ListCameras("cell-1");
  ASSERT_EQ(cell1->cameras_size(), 1);
  EXPECT_EQ(cell1->cameras(0).id(), "cam-a");
  EXPECT_EQ(cell1->cameras(0).serving_version(), 2);
  EXPECT_EQ(client_->ListCameras("cell-2")->cameras(0).serving_version(), 1);
  EXPECT_EQ(client_->ListCameras()->cameras_size(), 2);
}

TEST_F(ModelsTest, ExportAndImportOnAnotherServer) {
  Calibrate({{165, 200}});
  std::string file = (dir_.path() / "v1.json").string();
  auto out = testing::RunCtl(server_->address(),
                             {"models", "export", "acteck", "1", "--out", file});
  ASSERT_EQ(out.exit_code, 0) << out.err;
  auto original = client_->GetModel("acteck", 1);

  testing::TempDir other_dir;
  testing::ServerProcess other((other_dir.path() / "other.db").string());
  Client other_client(ClientOptions{other.address()});
  v1::RegisterCameraRequest reg;
  reg.mutable_camera()->set_id("twin");
  ASSERT_TRUE(other_client.RegisterCamera(reg).ok());
  v1::RunHeader h;
  h.set_camera_id("twin");
  ASSERT_TRUE(other_client.UploadRun(h, testing::ActeckRun()).ok());
  v1::TrainRequest t;
  t.set_camera_id("twin");
  ASSERT_TRUE(other_client.Train(t).ok());  // version 1 exists there already

  auto in =
      testing::RunCtl(other.address(), {"models", "import", "twin", file, "--json"});
  ASSERT_EQ(in.exit_code, 0) << in.err;
  json imported = json::parse(in.out);
  EXPECT_EQ(imported["version"], 2);
  EXPECT_EQ(imported["camera_id"], "twin");
  EXPECT_EQ(imported["origin"]["camera_id"], "acteck");
  EXPECT_EQ(imported["origin"]["version"], 1);
  EXPECT_EQ(imported["origin"]["server_build"], original->server_build());
  EXPECT_EQ(imported["origin"]["trained_at_unix"], original->trained_at_unix());
  auto copy = other_client.GetModel("twin", 2);
  ASSERT_TRUE(copy.ok());
  ASSERT_EQ(copy->ranges_size(), original->ranges_size());
  for (int i = 0; i < copy->ranges_size(); ++i) {
    const auto& a = original->ranges(i).fit();
    const auto& b = copy->ranges(i).fit();
    EXPECT_EQ(a.coef().intercept(), b.coef().intercept());
    EXPECT_EQ(a.coef().lux(), b.coef().lux());
    EXPECT_EQ(a.lux_min(), b.lux_min());
    EXPECT_EQ(a.measured_z_max_mm(), b.measured_z_max_mm());
  }
  EXPECT_EQ(copy->holdout().ranged().mae_mm(), original->holdout().ranged().mae_mm());
  Measurement m = testing::ActeckRun()[7].measured;
  EXPECT_EQ(other_client.Predict(PredictOf("twin", m, 2))->z_mm(),
            client_->Predict(PredictOf("acteck", m, 1))->z_mm());

  std::string bad = (dir_.path() / "bad.json").string();
  std::ofstream(bad) << "{\"ranges\": 12}";
  auto refused = testing::RunCtl(other.address(), {"models", "import", "twin", bad});
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.err.find("INVALID_ARGUMENT"), std::string::npos) << refused.err;
  EXPECT_EQ(other_client.ListModels("twin")->versions_size(), 2);
}

TEST_F(ModelsTest, DiffShowsFiguresSideBySide) {
  Calibrate({{165, 200}, {}});
  auto r = testing::RunCtl(server_->address(),
                           {"models", "diff", "acteck", "1", "2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json d = json::parse(r.out);
  EXPECT_NEAR(d["figures"]["per-range MAE mm"]["a"].get<double>(), 2.225, 5e-4);
  EXPECT_NEAR(d["figures"]["per-range MAE mm"]["b"].get<double>(), 2.728, 5e-4);
  EXPECT_EQ(d["figures"]["light ranges"]["a"], 3);
  EXPECT_EQ(d["figures"]["light ranges"]["b"], 1);
}

// The bar of the hot swap: concurrent callers while production flips between two
// versions, and not one failed or mixed answer.
TEST_F(ModelsTest, HotSwapUnderLoadFailsNoRequest) {
  Calibrate({{165, 200}, {}});
  auto samples = testing::ActeckRun();
  std::vector<double> z1, z2;
  for (const Sample& s : samples) {
    z1.push_back(client_->Predict(PredictOf("acteck", s.measured, 1))->z_mm());
    z2.push_back(client_->Predict(PredictOf("acteck", s.measured, 2))->z_mm());
  }
  std::atomic<bool> stop{false};
  std::atomic<int64_t> answers{0}, failures{0}, mismatches{0}, from_v1{0}, from_v2{0};
  auto check = [&](size_t i, const v1::Prediction& p) {
    ++answers;
    bool ok = (p.version() == 1 && p.z_mm() == z1[i]) ||
              (p.version() == 2 && p.z_mm() == z2[i]);
    if (!ok) ++mismatches;
    ++(p.version() == 1 ? from_v1 : from_v2);
  };
  std::vector<std::thread> callers;
  for (int t = 0; t < 4; ++t) {
    callers.emplace_back([&, t] {
      for (size_t i = t; !stop; i = (i + 1) % samples.size()) {
        auto p = client_->Predict(PredictOf("acteck", samples[i].measured));
        if (!p.ok()) {
          ++failures;
          continue;
        }
        check(i, *p);
      }
    });
  }
  for (int t = 0; t < 2; ++t) {
    callers.emplace_back([&, t] {
      v1::PredictionService::Stub stub(client_->channel());
      grpc::ClientContext ctx;
      auto stream = stub.PredictStream(&ctx);
      v1::Prediction p;
      for (size_t i = t; !stop; i = (i + 1) % samples.size()) {
        if (!stream->Write(PredictOf("acteck", samples[i].measured)) ||
            !stream->Read(&p)) {
          ++failures;
          break;
        }
        check(i, p);
      }
      stream->WritesDone();
      if (!stream->Finish().ok()) ++failures;
    });
  }
  int switches = 0;
  for (; switches < 120; ++switches) {
    auto moved = client_->ActivateModel("acteck", switches % 2 == 0 ? 2 : 1);
    if (!moved.ok()) ++failures;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stop = true;
  for (auto& c : callers) c.join();
  std::cout << "hot swap: " << switches << " production switches, " << answers
            << " answers (" << from_v1 << " from v1, " << from_v2 << " from v2), "
            << failures << " failed, " << mismatches << " mismatched\n";
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(from_v1, 0);
  EXPECT_GT(from_v2, 0);
  EXPECT_GE(answers, 1000);
}

std::vector<v1::ModelEvent> ReadUntilSynced(grpc::ClientReader<v1::ModelEvent>* reader) {
  std::vector<v1::ModelEvent> out;
  v1::ModelEvent e;
  while (reader->Read(&e)) {
    if (e.kind() == v1::ModelEvent::SYNCED) break;
    out.push_back(e);
  }
  return out;
}

TEST_F(ModelsTest, WatchModelsSendsCurrentAliasesThenEveryMove) {
  Calibrate({{165, 200}, {}});
  v1::ModelService::Stub stub(client_->channel());
  v1::WatchModelsRequest req;
  req.set_camera_id("acteck");
  {
    grpc::ClientContext ctx;
    auto reader = stub.WatchModels(&ctx, req);
    auto current = ReadUntilSynced(reader.get());
    ASSERT_EQ(current.size(), 1u);
    EXPECT_EQ(current[0].kind(), v1::ModelEvent::ALIAS_CURRENT);
    EXPECT_EQ(current[0].alias(), "production");
    EXPECT_EQ(current[0].version(), 1);

    ASSERT_TRUE(client_->ActivateModel("acteck", 2).ok());
    v1::ModelEvent e;
    ASSERT_TRUE(reader->Read(&e));
    EXPECT_EQ(e.kind(), v1::ModelEvent::ALIAS_MOVED);
    EXPECT_EQ(e.version(), 2);
    EXPECT_EQ(e.previous_version(), 1);
    EXPECT_GT(e.at_unix_ms(), 0);

    v1::TrainRequest t;
    t.set_camera_id("acteck");
    ASSERT_TRUE(client_->Train(t).ok());
    ASSERT_TRUE(reader->Read(&e));
    EXPECT_EQ(e.kind(), v1::ModelEvent::VERSION_CREATED);
    EXPECT_EQ(e.version(), 3);
    ctx.TryCancel();
    while (reader->Read(&e)) {
    }
    reader->Finish();
  }
  // What moved while nobody watched is in the current state of the next watch.
  ASSERT_TRUE(client_->ActivateModel("acteck", 3).ok());
  grpc::ClientContext ctx;
  auto reader = stub.WatchModels(&ctx, req);
  auto current = ReadUntilSynced(reader.get());
  ASSERT_EQ(current.size(), 1u);
  EXPECT_EQ(current[0].version(), 3);
  ctx.TryCancel();
  reader->Finish();
}

TEST_F(ModelsTest, WatchModelsEndsUnavailableAtShutdownAndResumesAfterRestart) {
  Calibrate({{165, 200}, {}});
  v1::WatchModelsRequest req;
  auto channel =
      grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
  v1::ModelService::Stub stub(channel);
  grpc::ClientContext ctx;
  auto reader = stub.WatchModels(&ctx, req);
  ASSERT_EQ(ReadUntilSynced(reader.get()).size(), 1u);
  ASSERT_TRUE(client_->ActivateModel("acteck", 2).ok());
  v1::ModelEvent e;
  ASSERT_TRUE(reader->Read(&e));
  client_.reset();
  auto stopped = std::async(std::launch::async, [&] { return server_->Stop(); });
  while (reader->Read(&e)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(stopped.get(), 0);

  Start();
  v1::ModelService::Stub again(client_->channel());
  grpc::ClientContext ctx2;
  auto reader2 = again.WatchModels(&ctx2, req);
  auto current = ReadUntilSynced(reader2.get());
  ASSERT_EQ(current.size(), 1u);
  EXPECT_EQ(current[0].version(), 2);
  ctx2.TryCancel();
  reader2->Finish();
}

}  // namespace
}  // namespace luxpose
