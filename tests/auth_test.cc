// Tokens and roles on a real server: who may do what, to which cameras, and what a
// refusal says.
#include "server/grpc/auth.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "client/client.h"
#include "tests/test_support.h"
#include "wire/sample.h"

namespace luxpose {
namespace {

using server::Sha256Hex;

using testing::ExpectStatus;

TEST(Sha256, MatchesTheStandardVector) {
  EXPECT_EQ(Sha256Hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(TokenTable, RefusesMalformedFiles) {
  EXPECT_FALSE(server::TokenTable::Parse("[]").ok());
  auto bad_role = server::TokenTable::Parse(
      R"({"tokens": [{"name": "x", "role": "root", "sha256": ")" + Sha256Hex("t") +
      R"("}]})");
  ASSERT_FALSE(bad_role.ok());
  EXPECT_NE(bad_role.status().message().find("'root'"), std::string::npos);
  EXPECT_FALSE(server::TokenTable::Parse(
                   R"({"tokens": [{"name": "x", "role": "admin", "sha256": "abc"}]})")
                   .ok());
}

class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    nlohmann::json tokens = {{"tokens", nlohmann::json::array()}};
    for (auto [name, role, cells] :
         std::vector<std::tuple<std::string, std::string, std::vector<std::string>>>{
             {"root", "admin", {}},
             {"op-1", "operator", {"cell-1"}},
             {"robot-1", "robot", {"cell-1"}},
             {"watcher", "viewer", {}}}) {
      tokens["tokens"].push_back({{"name", name},
                                  {"role", role},
                                  {"cells", cells},
                                  {"sha256", Sha256Hex("secret-" + name)}});
    }
    std::string file = (dir_.path() / "tokens.json").string();
    std::ofstream(file) << tokens.dump();
    server_ = std::make_unique<testing::ServerProcess>(
        (dir_.path() / "luxpose.db").string(),
        std::vector<std::string>{"--tokens", file});
    ASSERT_FALSE(server_->address().empty());
    admin_ = As("root");
    // Two cameras in two cells, each with a model.
    for (auto [id, cell] : {std::pair{"cam-1", "cell-1"}, {"cam-2", "cell-2"}}) {
      v1::RegisterCameraRequest reg;
      reg.mutable_camera()->set_id(id);
      reg.mutable_camera()->set_cell_id(cell);
      ASSERT_TRUE(admin_->RegisterCamera(reg).ok());
      v1::RunHeader h;
      h.set_camera_id(id);
      ASSERT_TRUE(admin_->UploadRun(h, testing::ActeckRun()).ok());
      v1::TrainRequest t;
      t.set_camera_id(id);
      ASSERT_TRUE(admin_->Train(t).ok());
    }
  }

  std::unique_ptr<Client> As(const std::string& name) {
    return std::make_unique<Client>(ClientOptions(
        server_->address(), ClientOptions::kDefaultTimeout, "secret-" + name));
  }
  static v1::PredictRequest PredictOn(const std::string& camera) {
    v1::PredictRequest req;
    req.set_camera_id(camera);
    Measurement m = testing::ActeckRun()[0].measured;
    wire::ToProto(m, req.mutable_measurement());
    return req;
  }

  testing::TempDir dir_;
  std::unique_ptr<testing::ServerProcess> server_;
  std::unique_ptr<Client> admin_;
};

TEST_F(AuthTest, MissingOrUnknownTokenIsUnauthenticated) {
  Client anonymous(ClientOptions{server_->address()});
  ExpectStatus(anonymous.ListCameras().status(), Code::kUnauthenticated,
               "authorization: Bearer");
  ExpectStatus(anonymous.Predict(PredictOn("cam-1")).status(), Code::kUnauthenticated,
               "no credentials");
  Client stranger(
      ClientOptions(server_->address(), ClientOptions::kDefaultTimeout, "guess"));
  ExpectStatus(stranger.ListCameras().status(), Code::kUnauthenticated, "unknown token");
}

TEST_F(AuthTest, RobotPredictsForItsCellsOnly) {
  auto robot = As("robot-1");
  auto p = robot->Predict(PredictOn("cam-1"));
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  ExpectStatus(
      robot->Predict(PredictOn("cam-2")).status(), Code::kPermissionDenied,
      "token 'robot-1' (robot) may not predict on camera 'cam-2' (cell 'cell-2')");
  v1::TrainRequest t;
  t.set_camera_id("cam-1");
  ExpectStatus(robot->Train(t).status(), Code::kPermissionDenied,
               "lacks permission 'train'");
  ExpectStatus(robot->ListRuns("cam-1").status(), Code::kPermissionDenied, "'read'");
  v1::SetExtrinsicsRequest place;
  place.set_camera_id("cam-1");
  place.set_clear(true);
  ExpectStatus(robot->SetExtrinsics(place).status(), Code::kPermissionDenied,
               "lacks permission 'activate'");
  EXPECT_TRUE(As("op-1")->SetExtrinsics(place).ok());
  // A camera that does not exist is in no cell: the answer says so, not "other cells".
  auto missing = robot->Predict(PredictOn("no-such-camera")).status();
  ExpectStatus(missing, Code::kNotFound, "no-such-camera");
  EXPECT_EQ(missing.message().find("other cells"), std::string::npos)
      << missing.message();

  v1::PredictionService::Stub stub(robot->channel());
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", "Bearer secret-robot-1");
  auto stream = stub.PredictStream(&ctx);
  v1::Prediction answer;
  ASSERT_TRUE(stream->Write(PredictOn("cam-1")));
  ASSERT_TRUE(stream->Read(&answer));
  stream->Write(PredictOn("cam-2"));
  stream->WritesDone();
  while (stream->Read(&answer)) {
  }
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::PERMISSION_DENIED);
}

// Robots and operators verify the cameras of their cells; a viewer only reads drift.
TEST_F(AuthTest, RobotsAndOperatorsVerifyTheirCellsOnly) {
  auto verify_on = [](const std::string& camera) {
    v1::VerifyRequest req;
    req.set_camera_id(camera);
    const Sample s = testing::ActeckRun()[0];
    wire::ToProto(s.measured, req.mutable_measurement());
    req.set_true_z_mm(s.true_z_mm);
    return req;
  };
  for (const char* who : {"robot-1", "op-1"}) {
    auto r = As(who)->Verify(verify_on("cam-1"));
    EXPECT_TRUE(r.ok()) << who << ": " << r.status().ToString();
    ExpectStatus(As(who)->Verify(verify_on("cam-2")).status(), Code::kPermissionDenied,
                 "may not verify on camera 'cam-2'");
  }
  auto viewer = As("watcher");
  ExpectStatus(viewer->Verify(verify_on("cam-1")).status(), Code::kPermissionDenied,
               "lacks permission 'verify'");
  auto drift = viewer->Drift("cam-1");
  ASSERT_TRUE(drift.ok()) << drift.status().ToString();
  EXPECT_EQ(drift->verifications(), 2);  // the robot's and the operator's
  // Copying verifications into training data is an operator's upload, not a robot's.
  v1::RunFromVerificationsRequest copy;
  copy.set_camera_id("cam-1");
  ExpectStatus(As("robot-1")->RunFromVerifications(copy).status(),
               Code::kPermissionDenied, "lacks permission 'upload'");
  auto copied = As("op-1")->RunFromVerifications(copy);
  ASSERT_TRUE(copied.ok()) << copied.status().ToString();
  EXPECT_EQ(copied->accepted(), 2);
}

TEST_F(AuthTest, OperatorManagesItsCellsOnly) {
  auto op = As("op-1");
  v1::RegisterCameraRequest reg;
  reg.mutable_camera()->set_id("cam-3");
  reg.mutable_camera()->set_cell_id("cell-1");
  EXPECT_TRUE(op->RegisterCamera(reg).ok());
  reg.mutable_camera()->set_id("cam-4");
  reg.mutable_camera()->set_cell_id("cell-2");
  ExpectStatus(op->RegisterCamera(reg).status(), Code::kPermissionDenied,
               "may not manage-cameras (cell 'cell-2')");
  v1::RunHeader h;
  h.set_camera_id("cam-1");
  EXPECT_TRUE(op->UploadRun(h, testing::ActeckRun()).ok());
  h.set_camera_id("cam-2");
  ExpectStatus(op->UploadRun(h, testing::ActeckRun()).status(), Code::kPermissionDenied,
               "may not upload on camera 'cam-2'");
  v1::TrainRequest t;
  t.set_camera_id("cam-1");
  EXPECT_TRUE(op->Train(t).ok());
  EXPECT_TRUE(op->ActivateModel("cam-1", 2).ok());
  ExpectStatus(op->ActivateModel("cam-2", 1).status(), Code::kPermissionDenied,
               "activate");
  ExpectStatus(op->Predict(PredictOn("cam-1")).status(), Code::kPermissionDenied,
               "'predict'");
  auto visible = op->ListCameras();
  ASSERT_TRUE(visible.ok());
  ASSERT_EQ(visible->cameras_size(), 2);  // cam-1 and cam-3, both in cell-1
  for (const auto& c : visible->cameras()) EXPECT_EQ(c.cell_id(), "cell-1");
  EXPECT_EQ(admin_->ListRuns("cam-2")->runs_size(), 1);
}

TEST_F(AuthTest, ViewerReadsButChangesNothing) {
  auto viewer = As("watcher");
  EXPECT_EQ(viewer->ListCameras()->cameras_size(), 2);
  EXPECT_TRUE(viewer->ListModels("cam-2").ok());
  v1::RegisterCameraRequest reg;
  reg.mutable_camera()->set_id("cam-9");
  ExpectStatus(viewer->RegisterCamera(reg).status(), Code::kPermissionDenied,
               "token 'watcher' (viewer) may not manage-cameras");
  ExpectStatus(viewer->DeleteCamera("cam-1").status(), Code::kPermissionDenied, "viewer");
  EXPECT_EQ(admin_->ListCameras()->cameras_size(), 2);
}

TEST_F(AuthTest, TokensAreNeverLogged) {
  auto robot = As("robot-1");
  EXPECT_TRUE(robot->Predict(PredictOn("cam-1")).ok());
  Client stranger(
      ClientOptions(server_->address(), ClientOptions::kDefaultTimeout, "guess-me"));
  EXPECT_FALSE(stranger.ListCameras().ok());
  std::string log = server_->Log();
  EXPECT_EQ(log.find("secret-"), std::string::npos);
  EXPECT_EQ(log.find("guess-me"), std::string::npos);
}

TEST(OpenServer, RefusesToServeOpenBeyondLoopback) {
  testing::TempDir dir;
  std::string db = (dir.path() / "luxpose.db").string();
  std::string cmd = std::string(LUXPOSE_SERVER_BIN) + " --listen 0.0.0.0:0 --db '" + db +
                    "' --metrics-listen '' > '" + (dir.path() / "log").string() +
                    "' 2>&1";
  int rc = std::system(cmd.c_str());
  EXPECT_NE(rc, 0);
  std::ifstream in(dir.path() / "log");
  std::string log((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(log.find("refusing to serve 0.0.0.0:0 without --tokens"), std::string::npos)
      << log;

  testing::ServerProcess insecure(db, {"--listen", "0.0.0.0:0", "--insecure"});
  EXPECT_FALSE(insecure.address().empty());
}

}  // namespace
}  // namespace luxpose
