// A battery of bad requests through a real channel, one per validation rule: each gets
// its status code and a message naming what was wrong, and the database file is
// byte-for-byte what it was before.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <thread>

#include "client/client.h"
#include "formats/csv.h"
#include "tests/test_support.h"

namespace luxpose {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

v1::RegisterCameraRequest CameraReq(const std::string& id) {
  v1::RegisterCameraRequest r;
  r.mutable_camera()->set_id(id);
  return r;
}

v1::PredictRequest PredictReq(const std::string& camera, double z, double lux,
                              int64_t version = 0, const std::string& alias = "") {
  v1::PredictRequest r;
  r.set_camera_id(camera);
  r.set_version(version);
  r.set_alias(alias);
  r.mutable_measurement()->set_x_mm(-12);
  r.mutable_measurement()->set_y_mm(30);
  r.mutable_measurement()->set_z_mm(z);
  r.mutable_measurement()->set_lux(lux);
  return r;
}

Status Upload(Client& c, const std::vector<v1::UploadRunRequest>& messages) {
  v1::CalibrationService::Stub stub(c.channel());
  grpc::ClientContext ctx;
  v1::UploadRunResponse resp;
  auto writer = stub.UploadRun(&ctx, &resp);
  int64_t sent = 0;
  bool open = true;
  for (const auto& m : messages) {
    sent += m.samples().samples_size();
    if (!(open = writer->Write(m))) break;
  }
  v1::UploadRunRequest end;  // the run is complete
  end.mutable_end()->set_samples_sent(sent);
  if (open) writer->Write(end);
  writer->WritesDone();
  return FromGrpc(writer->Finish());
}

v1::UploadRunRequest Header(const std::string& camera) {
  v1::UploadRunRequest m;
  m.mutable_header()->set_camera_id(camera);
  return m;
}

// A batch of the real run's samples, the `bad`-th changed by `spoil`.
v1::UploadRunRequest Batch(size_t bad, const std::function<void(v1::Sample*)>& spoil) {
  v1::UploadRunRequest m;
  auto samples = testing::ActeckRun();
  for (size_t i = 0; i < samples.size(); ++i) {
    v1::Sample* p = m.mutable_samples()->add_samples();
    p->set_measured_x_mm(samples[i].measured.x_mm);
    p->set_measured_y_mm(samples[i].measured.y_mm);
    p->set_measured_z_mm(samples[i].measured.z_mm);
    p->set_lux(samples[i].measured.lux);
    p->set_true_z_mm(samples[i].true_z_mm);
    if (i == bad) spoil(p);
  }
  return m;
}

struct Case {
  std::string name;
  std::function<Status()> call;
  Code code;
  std::string fragment;
};

TEST(Validation, EveryBadRequestIsNamedAndNothingStoredChanges) {
  testing::TempDir dir;
  std::string db = (dir.path() / "luxpose.db").string();
  auto start = [&] {
    return std::make_unique<testing::ServerProcess>(
        db, std::vector<std::string>{"--max-message-bytes", "200000"});
  };
  {
    auto server = start();
    auto client = std::make_unique<Client>(ClientOptions{server->address()});
    Client& c = *client;
    auto reg = CameraReq("cam");
    reg.mutable_camera()->set_cell_id("cell-1");
    ASSERT_TRUE(c.RegisterCamera(reg).ok());
    v1::RunHeader h;
    h.set_camera_id("cam");
    ASSERT_TRUE(c.UploadRun(h, testing::ActeckRun()).ok());
    v1::TrainRequest t;
    t.set_camera_id("cam");
    ASSERT_TRUE(c.Train(t).ok());
    ASSERT_TRUE(c.RegisterCamera(CameraReq("other")).ok());
    client.reset();  // an idle open channel holds a graceful shutdown for seconds
    ASSERT_EQ(server->Stop(), 0);
  }
  auto before = ReadFile(db);
  ASSERT_TRUE(before.ok());

  auto server = start();
  auto client = std::make_unique<Client>(ClientOptions{server->address()});
  Client& c = *client;
  auto with = [](std::function<void(v1::RegisterCameraRequest&)> f) {
    auto r = CameraReq("new-cam");
    f(r);
    return r;
  };
  auto vision = [](v1::RegisterCameraRequest& r) {
    auto* i = r.mutable_camera()->mutable_intrinsics();
    i->set_fx(1000);
    i->set_fy(1000);
    i->set_cx(320);
    i->set_cy(240);
    i->set_width(640);
    i->set_height(480);
    r.mutable_camera()->mutable_marker()->set_dictionary("DICT_6X6_250");
    r.mutable_camera()->mutable_marker()->set_side_mm(40);
  };
  v1::PredictBatchRequest huge;
  huge.set_camera_id("cam");
  for (int i = 0; i < 10000; ++i)
    *huge.add_measurements() = PredictReq("", 400, 100).measurement();

  std::vector<Case> cases = {
      {"id with a space", [&] { return c.RegisterCamera(CameraReq("bad id")).status(); },
       Code::kInvalidArgument, "camera id 'bad id' holds a character outside"},
      {"id too long",
       [&] { return c.RegisterCamera(CameraReq(std::string(65, 'c'))).status(); },
       Code::kInvalidArgument, "65 characters long; accepted: 1 to 64"},
      {"empty id", [&] { return c.RegisterCamera(CameraReq("")).status(); },
       Code::kInvalidArgument, "camera id is empty"},
      {"bad cell id",
       [&] {
         return c
             .RegisterCamera(
                 with([](auto& r) { r.mutable_camera()->set_cell_id("cell/1"); }))
             .status();
       },
       Code::kInvalidArgument, "cell id 'cell/1'"},
      {"descending boundaries",
       [&] {
         return c
             .RegisterCamera(with([](auto& r) {
               r.mutable_camera()->add_boundaries_lux(200);
               r.mutable_camera()->add_boundaries_lux(100);
             }))
             .status();
       },
       Code::kInvalidArgument, "strictly ascending: 100 follows 200"},
      {"NaN boundary",
       [&] {
         return c
             .RegisterCamera(
                 with([](auto& r) { r.mutable_camera()->add_boundaries_lux(kNaN); }))
             .status();
       },
       Code::kInvalidArgument, "is not a finite lux value > 0"},
      {"too few samples per range",
       [&] {
         return c
             .RegisterCamera(
                 with([](auto& r) { r.mutable_camera()->set_min_samples_per_range(2); }))
             .status();
       },
       Code::kInvalidArgument,
       "min_samples_per_range 2 is not accepted; accepted: 6 (coefficients + 1) to "
       "100000"},
      {"too many samples per range",
       [&] {
         return c
             .RegisterCamera(with([](auto& r) {
               r.mutable_camera()->set_min_samples_per_range(4294967295u);
             }))
             .status();
       },
       Code::kInvalidArgument, "min_samples_per_range 4294967295 is not accepted"},
      {"marker id beyond the dictionary",
       [&] {
         return c
             .RegisterCamera(with([&](auto& r) {
               vision(r);
               r.mutable_camera()->mutable_marker()->set_dictionary("DICT_4X4_50");
               r.mutable_camera()->mutable_marker()->add_marker_ids(50);
             }))
             .status();
       },
       Code::kInvalidArgument, "marker id 50 is not in DICT_4X4_50; accepted: 0 to 49"},
      {"marker id twice",
       [&] {
         return c
             .RegisterCamera(with([&](auto& r) {
               vision(r);
               r.mutable_camera()->mutable_marker()->add_marker_ids(3);
               r.mutable_camera()->mutable_marker()->add_marker_ids(3);
             }))
             .status();
       },
       Code::kInvalidArgument, "marker id 3 is listed twice"},
      {"duplicate camera", [&] { return c.RegisterCamera(CameraReq("cam")).status(); },
       Code::kAlreadyExists, "camera 'cam' is already registered"},
      {"long description",
       [&] {
         return c
             .RegisterCamera(with([](auto& r) {
               r.mutable_camera()->set_description(std::string(2000, 'd'));
             }))
             .status();
       },
       Code::kInvalidArgument, "description is 2000 bytes long; accepted: at most 1024"},
      {"negative focal length",
       [&] {
         return c
             .RegisterCamera(with([&](auto& r) {
               vision(r);
               r.mutable_camera()->mutable_intrinsics()->set_fx(-5);
             }))
             .status();
       },
       Code::kInvalidArgument,
       "intrinsics fx -5 is not accepted; accepted: a focal length of 1 to 100000 px"},
      {"unknown dictionary",
       [&] {
         return c
             .RegisterCamera(with([&](auto& r) {
               vision(r);
               r.mutable_camera()->mutable_marker()->set_dictionary("DICT_1X1");
             }))
             .status();
       },
       Code::kInvalidArgument, "'DICT_1X1' is not one of the accepted: DICT_4X4_50"},
      {"zero marker side",
       [&] {
         return c
             .RegisterCamera(with([&](auto& r) {
               vision(r);
               r.mutable_camera()->mutable_marker()->set_side_mm(0);
             }))
             .status();
       },
       Code::kInvalidArgument, "marker side_mm 0"},
      {"principal point outside",
       [&] {
         return c
             .RegisterCamera(with([&](auto& r) {
               vision(r);
               r.mutable_camera()->mutable_intrinsics()->set_cx(900);
             }))
             .status();
       },
       Code::kInvalidArgument, "intrinsics cx"},
      {"unknown camera", [&] { return c.GetCamera("ghost").status(); }, Code::kNotFound,
       "camera 'ghost' is not registered"},
      {"upload without header", [&] { return Upload(c, {Batch(99, [](auto*) {})}); },
       Code::kInvalidArgument, "the first UploadRun message must be a header"},
      {"upload to unknown camera",
       [&] {
         return Upload(c, {Header("ghost"), Batch(99, [](auto*) {})});
       },
       Code::kNotFound, "camera 'ghost' is not registered"},
      {"negative lux",
       [&] {
         return Upload(c, {Header("cam"), Batch(3, [](auto* s) { s->set_lux(-1); })});
       },
       Code::kInvalidArgument, "sample 4 lux: -1 is negative; accepted: finite lux >= 0"},
      {"NaN measured z",
       [&] {
         return Upload(
             c, {Header("cam"), Batch(0, [](auto* s) { s->set_measured_z_mm(kNaN); })});
       },
       Code::kInvalidArgument, "sample 1 measured_z_mm: nan is not a finite number"},
      {"zero true z",
       [&] {
         return Upload(c,
                       {Header("cam"), Batch(7, [](auto* s) { s->set_true_z_mm(0); })});
       },
       Code::kInvalidArgument, "sample 8 true_z_mm: 0 is not positive"},
      {"infinite x",
       [&] {
         return Upload(
             c, {Header("cam"), Batch(1, [](auto* s) { s->set_measured_x_mm(kInf); })});
       },
       Code::kInvalidArgument, "sample 2 measured_x_mm: inf is not a finite number"},
      {"negative stop",
       [&] {
         return Upload(c, {Header("cam"), Batch(2, [](auto* s) { s->set_stop(-3); })});
       },
       Code::kInvalidArgument, "sample 3 stop: -3 is negative"},
      {"empty run", [&] { return Upload(c, {Header("cam")}); }, Code::kInvalidArgument,
       "run has no samples; accepted: at least one"},
      {"two headers",
       [&] {
         return Upload(c, {Header("cam"), Header("cam")});
       },
       Code::kInvalidArgument, "one header, then only sample batches"},
      {"frames for a pose-only camera",
       [&] {
         return Upload(c, {Header("cam"), Batch(0, [](auto* s) {
                             s->set_measured_x_mm(0);
                             s->set_measured_y_mm(0);
                             s->set_measured_z_mm(0);
                             s->add_frames()->set_encoded("x");
                           })});
       },
       Code::kFailedPrecondition, "has no intrinsics and marker"},
      {"train on an unknown run",
       [&] {
         v1::TrainRequest t;
         t.set_camera_id("cam");
         t.add_run_ids(777);
         return c.Train(t).status();
       },
       Code::kNotFound, "run 777 is not a run of camera 'cam'"},
      {"train with bad boundaries",
       [&] {
         v1::TrainRequest t;
         t.set_camera_id("cam");
         t.mutable_boundaries()->add_boundaries_lux(-4);
         return c.Train(t).status();
       },
       Code::kInvalidArgument, "boundary -4 is not a finite lux value > 0"},
      {"train a camera without samples",
       [&] {
         v1::TrainRequest t;
         t.set_camera_id("other");
         return c.Train(t).status();
       },
       Code::kFailedPrecondition, "no samples to train on"},
      {"NaN lux", [&] { return c.Predict(PredictReq("cam", 400, kNaN)).status(); },
       Code::kInvalidArgument, "lux: nan is not a finite number"},
      {"negative z", [&] { return c.Predict(PredictReq("cam", -400, 100)).status(); },
       Code::kInvalidArgument, "z_mm: -400 is not positive"},
      {"negative version",
       [&] { return c.Predict(PredictReq("cam", 400, 100, -1)).status(); },
       Code::kInvalidArgument, "version -1 is negative"},
      {"unknown version",
       [&] { return c.Predict(PredictReq("cam", 400, 100, 99)).status(); },
       Code::kNotFound, "no model version 99"},
      {"version and alias",
       [&] { return c.Predict(PredictReq("cam", 400, 100, 1, "staging")).status(); },
       Code::kInvalidArgument, "give a version or an alias, not both"},
      {"unknown alias",
       [&] { return c.Predict(PredictReq("cam", 400, 100, 0, "canary")).status(); },
       Code::kNotFound, "camera 'cam' has no alias 'canary'"},
      {"outside the trained span",
       [&] { return c.Predict(PredictReq("cam", 4000, 230)).status(); },
       Code::kOutOfRange, "set allow_extrapolation to answer anyway"},
      {"camera without a model",
       [&] { return c.Predict(PredictReq("other", 400, 100)).status(); },
       Code::kFailedPrecondition, "has no trained model; train it first"},
      {"bad camera id in predict",
       [&] { return c.Predict(PredictReq("no such cam", 400, 100)).status(); },
       Code::kInvalidArgument, "camera id 'no such cam'"},
      {"delete the production version", [&] { return c.DeleteModel("cam", 1); },
       Code::kFailedPrecondition, "is what production points at"},
      {"bad alias name",
       [&] { return c.ActivateModel("cam", 1, "pro duction").status(); },
       Code::kInvalidArgument, "alias 'pro duction'"},
      {"rollback without history", [&] { return c.RollbackModel("cam").status(); },
       Code::kFailedPrecondition, "no earlier version to roll back to"},
      {"import without a fitted range",
       [&] {
         v1::ModelVersion m;
         m.add_ranges();
         return c.ImportModel("cam", m, false).status();
       },
       Code::kInvalidArgument, "model has no fitted light range"},
      {"import with an unknown interval scale",
       [&] {
         auto m = c.GetModel("cam", 1);
         if (!m.ok()) return m.status();
         v1::ModelVersion p = *m;
         p.mutable_interval()->mutable_scale()->set_kind("cubic");
         return c.ImportModel("cam", p, false).status();
       },
       Code::kInvalidArgument, "interval.scale.kind must be one of constant, z, z2, lux"},
      {"import with a scale that crosses zero",
       [&] {
         auto m = c.GetModel("cam", 1);
         if (!m.ok()) return m.status();
         v1::ModelVersion p = *m;
         p.mutable_interval()->mutable_scale()->set_kind("z");
         p.mutable_interval()->mutable_scale()->set_floor(0);
         return c.ImportModel("cam", p, false).status();
       },
       Code::kInvalidArgument, "a floor above 0"},
      {"version zero", [&] { return c.GetModel("cam", 0).status(); },
       Code::kInvalidArgument, "version 0 is not a version number; accepted: 1 or more"},
      {"another camera's run", [&] { return c.DeleteRun("other", 1).status(); },
       Code::kNotFound, "run 1 is not a run of camera 'other'"},
      {"message over the size limit", [&] { return c.PredictBatch(huge).status(); },
       Code::kResourceExhausted, ""},
  };
  ASSERT_GE(cases.size(), 30u);
  for (const Case& k : cases) {
    Status s = k.call();
    EXPECT_EQ(s.code(), k.code) << k.name << ": " << s.ToString();
    EXPECT_NE(s.message().find(k.fragment), std::string::npos)
        << k.name << ": '" << k.fragment << "' not in: " << s.message();
    // Every refusal of a handler carries its ErrorInfo (what gRPC itself refuses, a
    // message over the limit, has none).
    if (!k.fragment.empty()) {
      EXPECT_NE(s.info(), nullptr) << k.name << ": no ErrorInfo in " << s.ToString();
    }
  }
  std::cout << cases.size() << " bad requests, each answered with its code and reason\n";

  client.reset();
  ASSERT_EQ(server->Stop(), 0);
  auto after = ReadFile(db);
  ASSERT_TRUE(after.ok());
  EXPECT_TRUE(*before == *after) << "the database file changed";
}

// A training whose caller's deadline passed stores nothing.
TEST(Validation, TrainingPastItsDeadlineStoresNoVersion) {
  testing::TempDir dir;
  testing::ServerProcess server((dir.path() / "luxpose.db").string());
  Client c(ClientOptions{server.address()});
  ASSERT_TRUE(c.RegisterCamera(CameraReq("cam")).ok());
  std::vector<Sample> big;
  for (int k = 0; k < 1500; ++k) {
    for (const Sample& s : testing::ActeckRun()) big.push_back(s);
  }
  v1::RunHeader h;
  h.set_camera_id("cam");
  ASSERT_TRUE(c.UploadRun(h, big).ok());
  Client hasty(ClientOptions(server.address(), std::chrono::milliseconds(20)));
  v1::TrainRequest t;
  t.set_camera_id("cam");
  EXPECT_EQ(hasty.Train(t).status().code(), Code::kDeadlineExceeded);
  std::this_thread::sleep_for(std::chrono::seconds(2));  // let the server finish its part
  EXPECT_EQ(c.ListModels("cam")->versions_size(), 0);
  EXPECT_TRUE(c.Train(t).ok());  // with time enough it trains
}

// With one stream per connection, a second call on the same connection waits for the
// first to end, while another connection is served at once.
TEST(Validation, StreamsPerConnectionAreLimited) {
  testing::TempDir dir;
  testing::ServerProcess server((dir.path() / "luxpose.db").string(),
                                {"--max-streams-per-connection", "1"});
  Client c(ClientOptions(server.address(), std::chrono::milliseconds(1500)));
  ASSERT_TRUE(c.ListCameras().ok());
  v1::ModelService::Stub stub(c.channel());
  grpc::ClientContext watch_ctx;
  v1::WatchModelsRequest req;
  auto watch = stub.WatchModels(&watch_ctx, req);
  v1::ModelEvent e;
  ASSERT_TRUE(watch->Read(&e));  // SYNCED: the stream is open and holds the one slot
  EXPECT_EQ(c.ListCameras().status().code(), Code::kDeadlineExceeded);
  // Channels of one process share a connection; another process has its own.
  auto other =
      testing::RunCtl(server.address(), {"camera", "list", "--timeout-ms", "1500"});
  EXPECT_EQ(other.exit_code, 0) << other.err;
  watch_ctx.TryCancel();
  watch->Finish();
  EXPECT_TRUE(c.ListCameras().ok());
}

}  // namespace
}  // namespace luxpose
