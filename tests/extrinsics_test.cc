// Camera extrinsics on a real server: robot_T_camera fitted from noisy point pairs
// (through luxposectl, from a CSV), every kind of answer (unary, batch, stream, frame) in
// both frames, WatchModels told of each change, history and rollback, and degenerate
// input refused with nothing stored.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <thread>
#include <tuple>

#include "client/client.h"
#include "rig/render.h"
#include "tests/test_support.h"
#include "wire/sample.h"

namespace luxpose {
namespace {

using nlohmann::json;
using testing::ExpectStatus;

// The truth the pairs are drawn from: 37 degrees about a skewed axis, a translation.
Eigen::Matrix3d TrueRotation() {
  return Eigen::AngleAxisd(37.0 * M_PI / 180, Eigen::Vector3d(1, -2, 3).normalized())
      .toRotationMatrix();
}
const Eigen::Vector3d kTrueTranslation(412.5, -233.1, 87.9);

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// `n` pairs with robot positions off by up to `noise_mm` on each axis, as CSV.
std::string PairsCsv(int n, double noise_mm) {
  std::string csv =
      "camera_x_mm,camera_y_mm,camera_z_mm,robot_x_mm,robot_y_mm,robot_z_mm\n";
  cv::RNG rng(7);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c(rng.uniform(-150.0, 150.0), rng.uniform(-100.0, 100.0),
                            rng.uniform(300.0, 600.0));
    const Eigen::Vector3d noise(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0),
                                rng.uniform(-1.0, 1.0));
    const Eigen::Vector3d r = TrueRotation() * c + kTrueTranslation + noise_mm * noise;
    csv += Num(c.x()) + "," + Num(c.y()) + "," + Num(c.z()) + "," + Num(r.x()) + "," +
           Num(r.y()) + "," + Num(r.z()) + "\n";
  }
  return csv;
}

Eigen::Matrix3d RotationOf(const v1::Extrinsics& e) {
  Eigen::Matrix3d r;
  for (int k = 0; k < 9; ++k) r(k / 3, k % 3) = e.rotation(k);
  return r;
}

Eigen::Vector3d TranslationOf(const v1::Extrinsics& e) {
  return {e.translation().x_mm(), e.translation().y_mm(), e.translation().z_mm()};
}

// Expects `p`'s robot fields to be R p + t of its camera-frame fields, with the
// covariance R Σ Rᵀ and the interval's ends mapped. A passed-through x or y moves with
// z along the measured ray: Σ = σz² d dᵀ + diag(σx², σy², 0), d = (x/z, y/z, 1) of the
// measurement where passed through (0 where corrected), and the interval's ends lie
// along d.
void ExpectRobotFrame(const v1::Prediction& p, const v1::Extrinsics& e) {
  ASSERT_TRUE(p.has_robot_x_mm());
  const Eigen::Matrix3d r = RotationOf(e);
  const Eigen::Vector3d t = TranslationOf(e);
  const Eigen::Vector3d robot = r * Eigen::Vector3d(p.x_mm(), p.y_mm(), p.z_mm()) + t;
  EXPECT_NEAR(p.robot_x_mm(), robot.x(), 1e-9);
  EXPECT_NEAR(p.robot_y_mm(), robot.y(), 1e-9);
  EXPECT_NEAR(p.robot_z_mm(), robot.z(), 1e-9);
  EXPECT_EQ(p.extrinsics_id(), e.id());
  ASSERT_EQ(p.robot_covariance_mm2_size(), 9);
  const v1::Measurement& m = p.measured();
  const Eigen::Vector3d d(p.x_corrected() ? 0 : m.x_mm() / m.z_mm(),
                          p.y_corrected() ? 0 : m.y_mm() / m.z_mm(), 1);
  Eigen::Matrix3d sigma = p.z_sd_mm() * p.z_sd_mm() * d * d.transpose();
  sigma(0, 0) += p.x_sd_mm() * p.x_sd_mm();
  sigma(1, 1) += p.y_sd_mm() * p.y_sd_mm();
  const Eigen::Matrix3d cov = r * sigma * r.transpose();
  for (int k = 0; k < 9; ++k)
    EXPECT_NEAR(p.robot_covariance_mm2(k), cov(k / 3, k % 3), 1e-9);
  ASSERT_TRUE(p.has_robot_z_hi());
  const Eigen::Vector3d at(p.x_mm(), p.y_mm(), p.z_mm());
  const Eigen::Vector3d hi = r * (at + d * (p.z_hi_mm() - p.z_mm())) + t;
  EXPECT_NEAR(p.robot_z_hi().x_mm(), hi.x(), 1e-9);
  EXPECT_NEAR(p.robot_z_hi().z_mm(), hi.z(), 1e-9);
}

class ExtrinsicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<testing::ServerProcess>(Db());
    ASSERT_FALSE(server_->address().empty());
    client_ = std::make_unique<Client>(ClientOptions{server_->address()});
    v1::RegisterCameraRequest reg = testing::RigCamera("cam");
    for (double b : {165.0, 200.0}) reg.mutable_camera()->add_boundaries_lux(b);
    ASSERT_TRUE(client_->RegisterCamera(reg).ok());
    v1::RunHeader h;
    h.set_camera_id("cam");
    ASSERT_TRUE(client_->UploadRun(h, testing::ActeckRun()).ok());
    v1::TrainRequest t;
    t.set_camera_id("cam");
    ASSERT_TRUE(client_->Train(t).ok());
  }
  std::string Db() const { return (dir_.path() / "luxpose.db").string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_.path() / name).string();
    std::ofstream(path) << text;
    return path;
  }
  v1::PredictRequest Request() const {
    v1::PredictRequest req;
    req.set_camera_id("cam");
    wire::ToProto(testing::ActeckRun()[20].measured, req.mutable_measurement());
    return req;
  }

  testing::TempDir dir_;
  std::unique_ptr<testing::ServerProcess> server_;
  std::unique_ptr<Client> client_;
};

// Fitted through the CLI from 40 noisy pairs: the transform comes back within 0.1 mm
// and 0.01 degrees, and every kind of answer carries the robot frame.
TEST_F(ExtrinsicsTest, FittedFromPairsAndEveryAnswerInBothFrames) {
  auto before = client_->Predict(Request());
  ASSERT_TRUE(before.ok());
  EXPECT_FALSE(before->has_robot_x_mm());  // no extrinsics: camera frame only

  const std::string pairs = Write("pairs.csv", PairsCsv(40, 0.05));
  auto cli = testing::RunCtl(server_->address(),
                             {"camera", "extrinsics", "cam", "--pairs", pairs, "--json"});
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  json j = json::parse(cli.out);
  EXPECT_EQ(j["extrinsics"]["pairs"], 40);
  EXPECT_EQ(j["residuals_mm"].size(), 40u);
  auto got = client_->GetExtrinsics("cam");
  ASSERT_TRUE(got.ok() && got->has_extrinsics());
  const v1::Extrinsics& e = got->extrinsics();
  const double angle =
      Eigen::AngleAxisd(RotationOf(e) * TrueRotation().transpose()).angle() * 180 / M_PI;
  const double offset = (TranslationOf(e) - kTrueTranslation).norm();
  std::printf(
      "40 pairs, 0.05 mm noise: rotation within %.5f deg, translation within %.4f "
      "mm, RMS %.4f mm, largest residual %.4f mm\n",
      angle, offset, e.rms_mm(), e.max_residual_mm());
  EXPECT_LT(angle, 0.01);
  EXPECT_LT(offset, 0.1);
  EXPECT_NEAR(e.angle_deg(), 37, 0.01);
  EXPECT_EQ(e.set_by(), "open");

  auto unary = client_->Predict(Request());
  ASSERT_TRUE(unary.ok());
  ExpectRobotFrame(*unary, e);
  EXPECT_DOUBLE_EQ(unary->z_mm(), before->z_mm());  // the camera frame is unchanged

  v1::PredictBatchRequest batch;
  batch.set_camera_id("cam");
  for (int i : {5, 20, 30})
    wire::ToProto(testing::ActeckRun()[i].measured, batch.add_measurements());
  auto answers = client_->PredictBatch(batch);
  ASSERT_TRUE(answers.ok());
  for (const auto& p : answers->predictions()) ExpectRobotFrame(p, e);

  // A stream, smoothed: the robot frame follows the smoothed position.
  auto stub = v1::PredictionService::NewStub(client_->channel());
  grpc::ClientContext ctx;
  auto stream = stub->PredictStream(&ctx);
  for (int i = 0; i < 3; ++i) {
    v1::PredictRequest req = Request();
    req.mutable_measurement()->set_z_mm(req.measurement().z_mm() + i);
    if (i == 0) req.mutable_filter()->set_min_cutoff_hz(1);
    ASSERT_TRUE(stream->Write(req));
    v1::Prediction p;
    ASSERT_TRUE(stream->Read(&p));
    EXPECT_TRUE(p.filtered());
    ExpectRobotFrame(p, e);
  }
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());

  // A frame: each marker in both frames.
  rig::RigScene scene;
  cv::RNG rng(1);
  std::vector<uchar> png;
  cv::imencode(".png", rig::RenderFrame(scene, {-7, 33, 600}, {150}, rng), png);
  v1::FramePredictRequest f;
  f.set_camera_id("cam");
  f.mutable_frame()->set_encoded(std::string(png.begin(), png.end()));
  f.set_lux(150);
  auto frame = client_->PredictFrame(f);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  ASSERT_GT(frame->markers_size(), 0);
  for (const auto& m : frame->markers()) ExpectRobotFrame(m.prediction(), e);

  // luxposectl predict prints both.
  auto predict = testing::RunCtl(
      server_->address(),
      {"predict", "cam", "--x", "-12.4", "--y", "29.9", "--z", "600", "--lux", "180"});
  ASSERT_EQ(predict.exit_code, 0) << predict.err;
  EXPECT_NE(predict.out.find("corrected z "), std::string::npos) << predict.out;
  EXPECT_NE(predict.out.find("robot frame: x "), std::string::npos) << predict.out;

  // Stored: after a restart, answers still carry them.
  server_.reset();
  server_ = std::make_unique<testing::ServerProcess>(Db());
  client_ = std::make_unique<Client>(ClientOptions{server_->address()});
  auto again = client_->Predict(Request());
  ASSERT_TRUE(again.ok());
  ExpectRobotFrame(*again, e);
}

// While the extrinsics change under them, a batch answers from one snapshot (every
// answer names the same extrinsics) and a smoothed frame stream maps each answer with
// the extrinsics it names: robot - camera is that extrinsics' translation.
TEST_F(ExtrinsicsTest, BatchesAndFrameStreamsArePinnedToOneExtrinsicsWhileItChanges) {
  std::atomic<bool> done{false};
  std::mutex mu;
  std::map<int64_t, double> shift;  // extrinsics id -> its translation in x
  auto set = [&](int k) {
    v1::SetExtrinsicsRequest req;
    req.set_camera_id("cam");
    v1::Extrinsics* t = req.mutable_transform();
    for (double v : {1, 0, 0, 0, 1, 0, 0, 0, 1}) t->add_rotation(v);
    t->mutable_translation()->set_x_mm(10.0 * k);
    auto r = client_->SetExtrinsics(req);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    std::lock_guard lock(mu);
    shift[r->extrinsics().id()] = 10.0 * k;
  };
  set(1);
  std::thread changer([&] {
    for (int k = 2; !done; ++k) set(k);
  });
  auto shift_of = [&](int64_t id) {
    std::lock_guard lock(mu);
    auto it = shift.find(id);
    return it == shift.end() ? std::nan("") : it->second;
  };
  // (extrinsics id, robot x - camera x, where) of every answer: checked once the
  // changer has stopped, since an answer may name a change whose SetExtrinsics has not
  // yet returned to the changer.
  std::vector<std::tuple<int64_t, double, std::string>> answered;

  v1::PredictBatchRequest batch;
  batch.set_camera_id("cam");
  for (int i = 0; i < 10'000; ++i)
    wire::ToProto(testing::ActeckRun()[i % 41].measured, batch.add_measurements());
  std::set<int64_t> seen;
  for (int round = 0; round < 4; ++round) {
    auto answers = client_->PredictBatch(batch);
    ASSERT_TRUE(answers.ok()) << answers.status().ToString();
    std::set<int64_t> ids;
    for (const auto& p : answers->predictions()) {
      ids.insert(p.extrinsics_id());
      answered.emplace_back(p.extrinsics_id(), p.robot_x_mm() - p.x_mm(),
                            "batch " + std::to_string(round));
    }
    EXPECT_EQ(ids.size(), 1u) << "a batch mixed extrinsics";
    seen.insert(ids.begin(), ids.end());
  }

  rig::RigScene scene;
  cv::RNG rng(3);
  auto stub = v1::PredictionService::NewStub(client_->channel());
  grpc::ClientContext ctx;
  auto stream = stub->PredictFrameStream(&ctx);
  int mapped = 0;
  for (int i = 0; i < 40; ++i) {
    std::vector<uchar> png;
    cv::imencode(".png", rig::RenderFrame(scene, {-7, 33, 600.0 + i}, {150}, rng), png);
    v1::FramePredictRequest f;
    f.set_camera_id("cam");
    f.mutable_frame()->set_encoded(std::string(png.begin(), png.end()));
    f.set_lux(150);
    f.set_timestamp_us(1'000'000 + 33'000 * i);
    f.mutable_filter()->set_min_cutoff_hz(1);
    ASSERT_TRUE(stream->Write(f));
  }
  stream->WritesDone();
  v1::FramePredictResponse resp;
  while (stream->Read(&resp)) {
    for (const auto& m : resp.markers()) {
      const v1::Prediction& p = m.prediction();
      ASSERT_TRUE(p.has_robot_x_mm());
      answered.emplace_back(p.extrinsics_id(), p.robot_x_mm() - p.x_mm(),
                            "frame " + std::to_string(resp.sequence()));
      seen.insert(p.extrinsics_id());
      ++mapped;
    }
  }
  EXPECT_TRUE(stream->Finish().ok());
  done = true;
  changer.join();
  for (const auto& [id, robot_minus_camera, where] : answered) {
    ASSERT_NEAR(robot_minus_camera, shift_of(id), 1e-6)
        << where << " mapped with other extrinsics than the " << id << " it names";
  }
  EXPECT_GT(mapped, 30);
  std::printf(
      "%d frame answers and 4 batches of 10,000 over %zu extrinsics, %zu changes\n",
      mapped, seen.size(), shift.size());
}

// Each change is an event to watchers and a line of the history; rollback undoes the
// latest (repeatably), through the API and the CLI.
TEST_F(ExtrinsicsTest, HistoryRollbackAndEvents) {
  auto stub = v1::ModelService::NewStub(client_->channel());
  grpc::ClientContext watch_ctx;
  watch_ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  v1::WatchModelsRequest watch_req;
  watch_req.set_camera_id("cam");
  auto watch = stub->WatchModels(&watch_ctx, watch_req);
  v1::ModelEvent event;
  while (watch->Read(&event) && event.kind() != v1::ModelEvent::SYNCED) {
  }
  ASSERT_EQ(event.kind(), v1::ModelEvent::SYNCED);

  const std::string yaml = Write("t.yml",
                                 "# robot_T_camera, mm\n"
                                 "robot_T_camera:\n"
                                 "  - [0, -1, 0, 100]\n"
                                 "  - [1, 0, 0, -50.5]\n"
                                 "  - [0, 0, 1, 20]\n"
                                 "  - [0, 0, 0, 1]\n");
  auto set = testing::RunCtl(server_->address(),
                             {"camera", "extrinsics", "cam", "--matrix", yaml});
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_NE(set.out.find("rotation 90.0000°"), std::string::npos) << set.out;
  ASSERT_TRUE(watch->Read(&event));
  EXPECT_EQ(event.kind(), v1::ModelEvent::EXTRINSICS_CHANGED);
  EXPECT_EQ(event.previous_version(), 0);
  const int64_t first = event.version();
  EXPECT_GT(first, 0);

  const std::string pairs = Write("pairs.csv", PairsCsv(12, 0.05));
  ASSERT_EQ(testing::RunCtl(server_->address(),
                            {"camera", "extrinsics", "cam", "--pairs", pairs})
                .exit_code,
            0);
  ASSERT_TRUE(watch->Read(&event));
  EXPECT_EQ(event.kind(), v1::ModelEvent::EXTRINSICS_CHANGED);
  EXPECT_EQ(event.previous_version(), first);
  const int64_t second = event.version();

  auto history = client_->ListExtrinsics("cam");
  ASSERT_TRUE(history.ok());
  ASSERT_EQ(history->changes_size(), 2);
  EXPECT_EQ(history->current_id(), second);
  EXPECT_EQ(history->changes(0).extrinsics().source(), "matrix");

  // Rollback: the matrix again; rollback: none; once more: nothing left.
  auto back = testing::RunCtl(server_->address(),
                              {"camera", "extrinsics", "cam", "--rollback", "--json"});
  ASSERT_EQ(back.exit_code, 0) << back.err;
  EXPECT_EQ(json::parse(back.out)["extrinsics"]["id"], first);
  auto p = client_->Predict(Request());
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->extrinsics_id(), first);
  EXPECT_NEAR(p->robot_x_mm(), 100 - p->y_mm(), 1e-9);
  EXPECT_NEAR(p->robot_y_mm(), p->x_mm() - 50.5, 1e-9);
  ASSERT_TRUE(watch->Read(&event));
  EXPECT_EQ(event.version(), first);
  EXPECT_EQ(event.previous_version(), second);
  ASSERT_TRUE(client_->RollbackExtrinsics("cam").ok());
  EXPECT_FALSE(client_->Predict(Request())->has_robot_x_mm());
  ExpectStatus(client_->RollbackExtrinsics("cam").status(), Code::kFailedPrecondition,
               "no extrinsics change left to roll back");
  auto listed =
      testing::RunCtl(server_->address(), {"camera", "extrinsics", "cam", "--history"});
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_NE(listed.out.find("in force: none"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("(rolled back)"), std::string::npos) << listed.out;

  // --clear: a change of its own.
  ASSERT_TRUE(client_->RollbackExtrinsics("cam").status().code() ==
              Code::kFailedPrecondition);
  auto clear =
      testing::RunCtl(server_->address(), {"camera", "extrinsics", "cam", "--clear"});
  ASSERT_EQ(clear.exit_code, 0) << clear.err;
  EXPECT_NE(clear.out.find("no extrinsics"), std::string::npos) << clear.out;
  watch_ctx.TryCancel();
}

// Degenerate or malformed input is refused with what was wrong, and nothing is stored.
TEST_F(ExtrinsicsTest, BadInputIsRefusedAndStoresNothing) {
  auto refused = [&](const v1::SetExtrinsicsRequest& req, const std::string& fragment) {
    ExpectStatus(client_->SetExtrinsics(req).status(), Code::kInvalidArgument, fragment);
    EXPECT_EQ(client_->ListExtrinsics("cam")->changes_size(), 0) << fragment;
  };
  v1::SetExtrinsicsRequest req;
  req.set_camera_id("cam");
  auto add = [&](double cx, double cy, double cz) {
    v1::PointPair* p = req.mutable_pairs()->add_pairs();
    p->set_camera_x_mm(cx), p->set_camera_y_mm(cy), p->set_camera_z_mm(cz);
    p->set_robot_x_mm(cx + 1), p->set_robot_y_mm(cy), p->set_robot_z_mm(cz);
  };
  add(0, 0, 300);
  add(10, 0, 300);
  refused(req, "at least 3 point pairs; got 2");
  add(20, 0, 300);
  refused(req, "camera points are collinear");
  req.mutable_pairs()->clear_pairs();
  for (int i = 0; i < 3; ++i) add(5, 5, 400);
  refused(req, "camera points are coincident");
  add(50, -20, 350);
  req.mutable_pairs()->mutable_pairs(3)->set_robot_z_mm(NAN);
  refused(req, "point pair 4");

  v1::SetExtrinsicsRequest matrix;
  matrix.set_camera_id("cam");
  for (double r : {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.000002})
    matrix.mutable_transform()->add_rotation(r);
  refused(matrix, "not orthonormal");
  matrix.mutable_transform()->mutable_rotation()->RemoveLast();
  refused(matrix, "9 numbers");
  v1::SetExtrinsicsRequest none;
  none.set_camera_id("cam");
  refused(none, "say how");
  none.set_camera_id("nope");
  none.set_clear(true);
  ExpectStatus(client_->SetExtrinsics(none).status(), Code::kNotFound, "nope");

  const std::string bad = Write("bad.json", R"({"matrix": [[1, 0, 0], [0, 1, 0]]})");
  auto cli = testing::RunCtl(server_->address(),
                             {"camera", "extrinsics", "cam", "--matrix", bad});
  EXPECT_NE(cli.exit_code, 0);
  EXPECT_NE(cli.err.find("16 or 12 numbers; found 6"), std::string::npos) << cli.err;
  const std::string no_pairs = Write("empty.csv", "camera_x_mm,camera_y_mm\n1,2\n");
  cli = testing::RunCtl(server_->address(),
                        {"camera", "extrinsics", "cam", "--pairs", no_pairs});
  EXPECT_NE(cli.exit_code, 0);
  EXPECT_NE(cli.err.find("camera_z_mm"), std::string::npos) << cli.err;
  auto both = testing::RunCtl(server_->address(),
                              {"camera", "extrinsics", "cam", "--clear", "--rollback"});
  EXPECT_NE(both.exit_code, 0);
}

}  // namespace
}  // namespace luxpose
