// A real luxpose-server process on a loopback port, driven through the client library.
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "client/client.h"
#include "client/range_view.h"
#include "model/correction.h"
#include "model/trainer.h"
#include "tests/test_support.h"
#include "wire/sample.h"

namespace luxpose {
namespace {

using testing::ActeckRun;
using testing::ServerProcess;
using testing::TempDir;

v1::RegisterCameraRequest CameraRequest(const std::string& id,
                                        std::vector<double> ranges) {
  v1::RegisterCameraRequest req;
  req.mutable_camera()->set_id(id);
  req.mutable_camera()->set_cell_id("cell-7");
  for (double b : ranges) req.mutable_camera()->add_boundaries_lux(b);
  return req;
}

v1::RunHeader Header(const std::string& camera_id, bool skip_invalid = false) {
  v1::RunHeader h;
  h.set_camera_id(camera_id);
  h.set_source_file("acteck_cw760.csv");
  h.set_skip_invalid(skip_invalid);
  return h;
}

v1::PredictRequest PredictOf(const std::string& camera_id, const Measurement& m,
                             int64_t version = 0, bool extrapolate = false) {
  v1::PredictRequest req;
  req.set_camera_id(camera_id);
  req.set_version(version);
  req.set_allow_extrapolation(extrapolate);
  wire::ToProto(m, req.mutable_measurement());
  return req;
}

using testing::ExpectStatus;

class ServerTest : public ::testing::Test {
 protected:
  void Start(std::vector<std::string> args = {}) {
    server_.reset();
    server_ =
        std::make_unique<ServerProcess>((dir_.path() / "luxpose.db").string(), args);
    ASSERT_FALSE(server_->address().empty());
    client_ = std::make_unique<Client>(ClientOptions{server_->address()});
  }
  void SetUp() override { Start(); }

  // Registers the Acteck camera with boundaries 165,200, uploads the real run, trains.
  v1::ModelVersion Calibrate(const std::string& id = "acteck") {
    EXPECT_TRUE(client_->RegisterCamera(CameraRequest(id, {165, 200})).ok());
    auto up = client_->UploadRun(Header(id), ActeckRun());
    EXPECT_TRUE(up.ok()) << up.status().ToString();
    v1::TrainRequest req;
    req.set_camera_id(id);
    // The published method: the camera's ranges, the linear features.
    req.set_method("fixed");
    for (const char* f : {"x", "y", "z", "lux"}) req.add_features(f);
    auto model = client_->Train(req);
    EXPECT_TRUE(model.ok()) << model.status().ToString();
    return model.ok() ? *model : v1::ModelVersion{};
  }

  static ModelVersion InProcessModel() {
    TrainOptions o;
    o.light_ranges = *LightRanges::Make({165, 200});
    o.method = Method::kFixed;
    o.features = FeatureSet();
    return *TrainModel(ActeckRun(), o);
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<Client> client_;
};

TEST_F(ServerTest, TrainsAndServesTheInProcessModel) {
  v1::ModelVersion model = Calibrate();
  EXPECT_EQ(model.version(), 1);
  EXPECT_EQ(model.ranges_size(), 3);
  EXPECT_NEAR(model.raw().mae_mm(), 133.385, 5e-4);
  EXPECT_NEAR(model.ranged().mae_mm(), 2.225, 5e-4);
  EXPECT_NEAR(model.holdout().simple().mae_mm(), 3.302, 5e-4);
  EXPECT_NEAR(model.holdout().ranged().mae_mm(), 4.027, 5e-4);

  ModelVersion expected = InProcessModel();
  for (const Sample& s : ActeckRun()) {
    auto p = client_->Predict(PredictOf("acteck", s.measured));
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    auto c = Correct(expected, s.measured, false);
    ASSERT_TRUE(c.ok());
    EXPECT_NEAR(p->z_mm(), c->z_mm, 1e-9);
    EXPECT_EQ(p->range(), c->range);
    EXPECT_EQ(p->version(), 1);
    // x passed through along the measured ray.
    EXPECT_NEAR(p->x_mm(), c->x_mm, 1e-9);
    EXPECT_NEAR(p->x_mm() / p->z_mm(), s.measured.x_mm / s.measured.z_mm, 1e-12);
    EXPECT_EQ(p->measured().z_mm(), s.measured.z_mm);
    EXPECT_FALSE(p->extrapolated());
  }
}

TEST_F(ServerTest, BatchAndStreamAnswerLikeUnary) {
  Calibrate();
  auto samples = ActeckRun();
  v1::PredictBatchRequest batch;
  batch.set_camera_id("acteck");
  for (const Sample& s : samples)
    *batch.add_measurements() = PredictOf("", s.measured).measurement();
  auto b = client_->PredictBatch(batch);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  ASSERT_EQ(b->predictions_size(), static_cast<int>(samples.size()));

  v1::PredictionService::Stub stub(client_->channel());
  grpc::ClientContext ctx;
  auto stream = stub.PredictStream(&ctx);
  for (size_t i = 0; i < samples.size(); ++i) {
    ASSERT_TRUE(stream->Write(PredictOf("acteck", samples[i].measured)));
    v1::Prediction p;
    ASSERT_TRUE(stream->Read(&p));
    EXPECT_EQ(p.z_mm(), b->predictions(static_cast<int>(i)).z_mm());
    auto unary = client_->Predict(PredictOf("acteck", samples[i].measured));
    EXPECT_EQ(unary->z_mm(), p.z_mm());
  }
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());

  // Intervals at the batch's confidence, as unary gives them; one the 41 held-out
  // residuals cannot give fails the batch.
  batch.set_confidence(0.8);
  b = client_->PredictBatch(batch);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  for (size_t i = 0; i < samples.size(); ++i) {
    v1::PredictRequest one = PredictOf("acteck", samples[i].measured);
    one.set_confidence(0.8);
    auto unary = client_->Predict(one);
    ASSERT_TRUE(unary.ok());
    const v1::Prediction& p = b->predictions(static_cast<int>(i));
    EXPECT_EQ(p.confidence(), 0.8);
    EXPECT_EQ(p.z_lo_mm(), unary->z_lo_mm());
    EXPECT_EQ(p.z_hi_mm(), unary->z_hi_mm());
  }
  batch.set_confidence(0.99);
  ExpectStatus(client_->PredictBatch(batch).status(), Code::kFailedPrecondition,
               "held-out residuals");
  batch.set_confidence(1.5);
  ExpectStatus(client_->PredictBatch(batch).status(), Code::kInvalidArgument,
               "outside (0, 1)");
}

TEST_F(ServerTest, RestartServesTheSameModelImmediately) {
  Calibrate();
  auto samples = ActeckRun();
  std::vector<double> before;
  for (const Sample& s : samples)
    before.push_back(client_->Predict(PredictOf("acteck", s.measured))->z_mm());
  // An idle connected client holds a graceful shutdown for its GOAWAY handshake (about
  // 5 s); close it first, as a restarting operator's tools would.
  client_.reset();
  EXPECT_EQ(server_->Stop(), 0);
  Start();
  auto camera = client_->GetCamera("acteck");
  ASSERT_TRUE(camera.ok());
  EXPECT_EQ(camera->serving_version(), 1);
  for (size_t i = 0; i < samples.size(); ++i) {
    auto p = client_->Predict(PredictOf("acteck", samples[i].measured));
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    EXPECT_EQ(p->z_mm(), before[i]);
  }
}

TEST_F(ServerTest, NewVersionServesOnlyWhenActivatedAndOldStaysAddressable) {
  Calibrate();
  v1::TrainRequest req;
  req.set_camera_id("acteck");
  req.mutable_boundaries();  // one range: the simple model per range
  req.set_method("simple");
  for (const char* f : {"x", "y", "z", "lux"}) req.add_features(f);  // the published
  auto v2 = client_->Train(req);
  ASSERT_TRUE(v2.ok()) << v2.status().ToString();
  EXPECT_EQ(v2->version(), 2);
  EXPECT_EQ(v2->ranges_size(), 1);
  EXPECT_TRUE(v2->aliases().empty());
  Measurement m = ActeckRun()[10].measured;
  EXPECT_EQ(client_->Predict(PredictOf("acteck", m))->version(), 1);

  auto moved = client_->ActivateModel("acteck", 2);
  ASSERT_TRUE(moved.ok()) << moved.status().ToString();
  EXPECT_EQ(moved->previous_version(), 1);
  auto latest = client_->Predict(PredictOf("acteck", m));
  auto old = client_->Predict(PredictOf("acteck", m, 1));
  ASSERT_TRUE(latest.ok() && old.ok());
  EXPECT_EQ(latest->version(), 2);
  EXPECT_EQ(old->version(), 1);
  const auto& c = v2->simple().coef();
  EXPECT_NEAR(
      latest->z_mm(),
      c.intercept() + c.x() * m.x_mm + c.y() * m.y_mm + c.z() * m.z_mm + c.lux() * m.lux,
      1e-9);
  auto list = client_->ListModels("acteck");
  ASSERT_TRUE(list.ok());
  EXPECT_EQ(list->versions_size(), 2);
  ExpectStatus(client_->Predict(PredictOf("acteck", m, 99)).status(), Code::kNotFound,
               "no model version 99");
}

TEST_F(ServerTest, BadCamerasAreRefusedWithReasons) {
  ExpectStatus(client_->RegisterCamera(CameraRequest("bad id!", {})).status(),
               Code::kInvalidArgument, "camera id 'bad id!'");
  ExpectStatus(client_->RegisterCamera(CameraRequest(std::string(65, 'a'), {})).status(),
               Code::kInvalidArgument, "65 characters");
  ExpectStatus(client_->RegisterCamera(CameraRequest("c1", {200, 100})).status(),
               Code::kInvalidArgument, "strictly ascending");
  ExpectStatus(client_->RegisterCamera(CameraRequest("c1", {-5})).status(),
               Code::kInvalidArgument, "not a finite lux value > 0");
  auto few = CameraRequest("c1", {});
  few.mutable_camera()->set_min_samples_per_range(3);
  ExpectStatus(client_->RegisterCamera(few).status(), Code::kInvalidArgument,
               "min_samples_per_range 3");
  auto both = CameraRequest("c1", {100});
  both.set_single_range(true);
  ExpectStatus(client_->RegisterCamera(both).status(), Code::kInvalidArgument,
               "single_range");

  auto ok = client_->RegisterCamera(CameraRequest("c1", {}));
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(std::vector<double>(ok->boundaries_lux().begin(), ok->boundaries_lux().end()),
            (std::vector<double>{100, 200}));
  EXPECT_EQ(ok->min_samples_per_range(), 8u);
  ExpectStatus(client_->RegisterCamera(CameraRequest("c1", {150})).status(),
               Code::kAlreadyExists, "already registered");
  EXPECT_EQ(client_->GetCamera("c1")->boundaries_lux_size(), 2);
  ExpectStatus(client_->GetCamera("nope").status(), Code::kNotFound,
               "'nope' is not registered");
  ExpectStatus(client_->DeleteCamera("nope").status(), Code::kNotFound, "not registered");
}

TEST_F(ServerTest, InvalidSamplesRejectTheRunAndStoreNothing) {
  ASSERT_TRUE(client_->RegisterCamera(CameraRequest("acteck", {165, 200})).ok());
  auto samples = ActeckRun();
  samples[4].measured.lux = -3;
  samples[9].measured.z_mm = std::numeric_limits<double>::quiet_NaN();
  auto up = client_->UploadRun(Header("acteck"), samples);
  ExpectStatus(up.status(), Code::kInvalidArgument, "2 of 41 samples are invalid");
  ExpectStatus(up.status(), Code::kInvalidArgument, "sample 5 lux: -3 is negative");
  ExpectStatus(up.status(), Code::kInvalidArgument, "sample 10 measured_z_mm: nan");
  EXPECT_EQ(client_->ListRuns("acteck")->runs_size(), 0);

  auto skipped = client_->UploadRun(Header("acteck", true), samples);
  ASSERT_TRUE(skipped.ok()) << skipped.status().ToString();
  EXPECT_EQ(skipped->accepted(), 39);
  EXPECT_EQ(skipped->rejected(), 2);
  ASSERT_EQ(skipped->errors_size(), 2);
  EXPECT_EQ(skipped->errors(0).row(), 5);
  EXPECT_EQ(skipped->errors(0).field(), "lux");
  auto runs = client_->ListRuns("acteck");
  ASSERT_EQ(runs->runs_size(), 1);
  EXPECT_EQ(runs->runs(0).samples(), 39);

  ExpectStatus(client_->UploadRun(Header("ghost"), ActeckRun()).status(), Code::kNotFound,
               "'ghost' is not registered");
  ExpectStatus(client_->UploadRun(Header("acteck"), {}).status(), Code::kInvalidArgument,
               "no samples");
  EXPECT_EQ(client_->ListRuns("acteck")->runs_size(), 1);
}

TEST_F(ServerTest, UploadStreamMustStartWithAHeader) {
  ASSERT_TRUE(client_->RegisterCamera(CameraRequest("acteck", {})).ok());
  v1::CalibrationService::Stub stub(client_->channel());
  grpc::ClientContext ctx;
  v1::UploadRunResponse resp;
  auto writer = stub.UploadRun(&ctx, &resp);
  v1::UploadRunRequest msg;
  msg.mutable_samples()->add_samples()->set_lux(100);
  writer->Write(msg);
  writer->WritesDone();
  ExpectStatus(FromGrpc(writer->Finish()), Code::kInvalidArgument, "must be a header");
}

TEST_F(ServerTest, OversizedRunIsResourceExhausted) {
  Start({"--max-samples-per-run", "30"});
  ASSERT_TRUE(client_->RegisterCamera(CameraRequest("acteck", {})).ok());
  ExpectStatus(client_->UploadRun(Header("acteck"), ActeckRun()).status(),
               Code::kResourceExhausted, "more than 30 samples");
  EXPECT_EQ(client_->ListRuns("acteck")->runs_size(), 0);
}

TEST_F(ServerTest, TrainingErrorsNameTheProblem) {
  v1::TrainRequest req;
  req.set_camera_id("ghost");
  ExpectStatus(client_->Train(req).status(), Code::kNotFound, "not registered");
  ASSERT_TRUE(client_->RegisterCamera(CameraRequest("acteck", {165, 200})).ok());
  req.set_camera_id("acteck");
  ExpectStatus(client_->Train(req).status(), Code::kFailedPrecondition, "no samples");

  auto samples = ActeckRun();
  samples.resize(7);
  ASSERT_TRUE(client_->UploadRun(Header("acteck"), samples).ok());
  ExpectStatus(client_->Train(req).status(), Code::kFailedPrecondition,
               "too few samples: 7");
  ASSERT_TRUE(client_->UploadRun(Header("acteck"), ActeckRun()).ok());

  req.add_run_ids(12345);
  ExpectStatus(client_->Train(req).status(), Code::kNotFound, "run 12345");
  req.clear_run_ids();
  req.mutable_boundaries()->add_boundaries_lux(300);
  req.mutable_boundaries()->add_boundaries_lux(100);
  ExpectStatus(client_->Train(req).status(), Code::kInvalidArgument,
               "strictly ascending");
  EXPECT_EQ(client_->ListModels("acteck")->versions_size(), 0);
}

TEST_F(ServerTest, PredictErrorsNameTheProblemAndChangeNothing) {
  ASSERT_TRUE(client_->RegisterCamera(CameraRequest("fresh", {})).ok());
  Measurement m{-12, 30, 500, 150};
  ExpectStatus(client_->Predict(PredictOf("fresh", m)).status(),
               Code::kFailedPrecondition, "no trained model");
  ExpectStatus(client_->Predict(PredictOf("ghost", m)).status(), Code::kNotFound,
               "not registered");
  Calibrate();
  Measurement nan_lux{-12, 30, 500, std::numeric_limits<double>::quiet_NaN()};
  ExpectStatus(client_->Predict(PredictOf("acteck", nan_lux)).status(),
               Code::kInvalidArgument, "lux: nan is not a finite number");
  Measurement negative{-12, 30, 500, -1};
  ExpectStatus(client_->Predict(PredictOf("acteck", negative)).status(),
               Code::kInvalidArgument, "negative");
  Measurement far{-12, 30, 2000, 230};
  // Named with what the range answers: its measured z (trained 322.79..589.16 mm),
  // widened where its edges held.
  ExpectStatus(client_->Predict(PredictOf("acteck", far)).status(), Code::kOutOfRange,
               "in z (2000): lux 200..");
  auto range = client_->GetModel("acteck", 1);
  ASSERT_TRUE(range.ok());
  const v1::RangeModel& top = range->ranges(2);
  EXPECT_LE(AnswersZFrom(top), 322.79);
  EXPECT_GE(AnswersZTo(top), 589.16);
  auto allowed = client_->Predict(PredictOf("acteck", far, 0, true));
  ASSERT_TRUE(allowed.ok());
  EXPECT_TRUE(allowed->extrapolated());
  ExpectStatus(client_->Predict(PredictOf("acteck", m, -2)).status(),
               Code::kInvalidArgument, "version -2");

  v1::PredictBatchRequest batch;
  batch.set_camera_id("acteck");
  *batch.add_measurements() = PredictOf("", ActeckRun()[0].measured).measurement();
  *batch.add_measurements() = PredictOf("", far).measurement();
  ExpectStatus(client_->PredictBatch(batch).status(), Code::kOutOfRange,
               "measurement 1:");

  auto models = client_->ListModels("acteck");
  ASSERT_EQ(models->versions_size(), 1);
  EXPECT_EQ(client_->ListRuns("acteck")->runs(0).samples(), 41);
}

TEST_F(ServerTest, SkippedRangeAnswersFailedPrecondition) {
  ASSERT_TRUE(client_->RegisterCamera(CameraRequest("half", {165, 200})).ok());
  auto all = ActeckRun();
  std::vector<Sample> half;
  for (size_t i = 0; i < all.size(); i += 2) half.push_back(all[i]);
  ASSERT_TRUE(client_->UploadRun(Header("half"), half).ok());
  v1::TrainRequest req;
  req.set_camera_id("half");
  req.set_method("fixed");  // by default the simple model serves these 21 stops
  auto model = client_->Train(req);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_NE(model->ranges(1).skipped_reason().find("too few samples: 4"),
            std::string::npos);
  ExpectStatus(client_->Predict(PredictOf("half", {-13, 38, 600, 180}, 0, true)).status(),
               Code::kFailedPrecondition, "light range 1 [165, 200) lux");
}

TEST_F(ServerTest, DeletingACameraRemovesEverything) {
  Calibrate("gone");
  Calibrate("kept");
  auto d = client_->DeleteCamera("gone");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->runs_deleted(), 1);
  EXPECT_EQ(d->samples_deleted(), 41);
  EXPECT_EQ(d->versions_deleted(), 1);
  Measurement m = ActeckRun()[0].measured;
  ExpectStatus(client_->Predict(PredictOf("gone", m)).status(), Code::kNotFound,
               "not registered");
  ExpectStatus(client_->ListRuns("gone").status(), Code::kNotFound, "not registered");
  EXPECT_TRUE(client_->Predict(PredictOf("kept", m)).ok());
  auto cameras = client_->ListCameras();
  ASSERT_EQ(cameras->cameras_size(), 1);
  EXPECT_EQ(cameras->cameras(0).id(), "kept");
  ExpectStatus(client_->DeleteRun("kept", 999).status(), Code::kNotFound, "run 999");
}

TEST_F(ServerTest, HealthIsServing) {
  auto h = client_->Health();
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  EXPECT_EQ(*h, "SERVING");
}

// grpc.reflection.v1alpha: a list_services request (field 7, empty string) answered with
// the service names.
TEST_F(ServerTest, ReflectionListsTheServices) {
  grpc::GenericStub stub(client_->channel());
  grpc::ClientContext ctx;
  grpc::CompletionQueue cq;
  auto call = stub.PrepareCall(
      &ctx, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  void* tag = nullptr;
  bool ok = false;
  auto step = [&](intptr_t t) {
    EXPECT_TRUE(cq.Next(&tag, &ok));
    EXPECT_EQ(reinterpret_cast<intptr_t>(tag), t);
    return ok;
  };
  call->StartCall(reinterpret_cast<void*>(1));
  ASSERT_TRUE(step(1));
  grpc::Slice slice(std::string("\x3a\x00", 2));
  grpc::ByteBuffer request(&slice, 1), response;
  call->Write(request, reinterpret_cast<void*>(2));
  ASSERT_TRUE(step(2));
  call->Read(&response, reinterpret_cast<void*>(3));
  ASSERT_TRUE(step(3));
  call->WritesDone(reinterpret_cast<void*>(4));
  step(4);
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  step(5);
  std::vector<grpc::Slice> slices;
  response.Dump(&slices);
  std::string bytes;
  for (const auto& s : slices)
    bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  EXPECT_NE(bytes.find("luxpose.v1.PredictionService"), std::string::npos);
  EXPECT_NE(bytes.find("luxpose.v1.CalibrationService"), std::string::npos);
  EXPECT_NE(bytes.find("luxpose.v1.ModelService"), std::string::npos);
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
}

}  // namespace
}  // namespace luxpose
