// The Prometheus endpoint of a real server: values move as the server works, the
// exposition passes promtool, and the dashboard queries only series it exposes.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <sstream>

#include "client/client.h"
#include "rig/render.h"
#include "tests/test_support.h"
#include "wire/sample.h"

namespace luxpose {
namespace {

// The value of one series in a scrape, by its exact name and labels as exposed
// (`name{a="b",c="d"}`); -1 when absent.
double Value(const std::string& scrape, const std::string& series) {
  std::istringstream in(scrape);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(series + " ", 0) == 0)
      return std::stod(line.substr(series.size() + 1));
  }
  return -1;
}

v1::PredictRequest PredictOf(const Measurement& m) {
  v1::PredictRequest req;
  req.set_camera_id("acteck");
  wire::ToProto(m, req.mutable_measurement());
  return req;
}

class MetricsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ =
        std::make_unique<testing::ServerProcess>((dir_.path() / "luxpose.db").string());
    ASSERT_GT(server_->metrics_port(), 0);
    client_ = std::make_unique<Client>(ClientOptions{server_->address()});
  }
  std::string Scrape() { return testing::HttpGet(server_->metrics_port(), "/metrics"); }

  testing::TempDir dir_;
  std::unique_ptr<testing::ServerProcess> server_;
  std::unique_ptr<Client> client_;
};

TEST_F(MetricsTest, ValuesMoveAsTheServerWorks) {
  const std::string predict_ok =
      "luxpose_rpc_requests_total{code=\"OK\",method=\"luxpose.v1.PredictionService/"
      "Predict\"}";
  const std::string predict_out =
      "luxpose_rpc_requests_total{code=\"OUT_OF_RANGE\",method=\"luxpose.v1."
      "PredictionService/"
      "Predict\"}";
  std::string before = Scrape();
  ASSERT_FALSE(before.empty());
  EXPECT_EQ(Value(before, predict_ok), -1);
  EXPECT_EQ(Value(before, "luxpose_samples_stored"), 0);

  v1::RegisterCameraRequest reg;
  reg.mutable_camera()->set_id("acteck");
  for (double b : {165.0, 200.0}) reg.mutable_camera()->add_boundaries_lux(b);
  ASSERT_TRUE(client_->RegisterCamera(reg).ok());
  v1::RunHeader h;
  h.set_camera_id("acteck");
  ASSERT_TRUE(client_->UploadRun(h, testing::ActeckRun()).ok());
  v1::TrainRequest t;
  t.set_camera_id("acteck");
  t.set_method("fixed");  // the published method: the camera's ranges
  for (const char* f : {"x", "y", "z", "lux"}) t.add_features(f);
  ASSERT_TRUE(client_->Train(t).ok());
  auto samples = testing::ActeckRun();
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(client_->Predict(PredictOf(samples[i].measured)).ok());
  EXPECT_FALSE(client_->Predict(PredictOf({-12, 30, 5000, 230})).ok());  // z far outside
  EXPECT_FALSE(
      client_->Predict(PredictOf({-12, 30, 400, 5000})).ok());  // lux above the span

  std::string after = Scrape();
  EXPECT_EQ(Value(after, predict_ok), 5);
  EXPECT_EQ(Value(after, predict_out), 2);
  EXPECT_EQ(Value(after, "luxpose_samples_stored"), 41);
  EXPECT_EQ(Value(after, "luxpose_runs_stored"), 1);
  EXPECT_EQ(Value(after, "luxpose_trainings_total{result=\"ok\"}"), 1);
  EXPECT_EQ(Value(after, "luxpose_training_duration_seconds_count"), 1);
  EXPECT_EQ(Value(after, "luxpose_production_version{camera=\"acteck\"}"), 1);
  EXPECT_EQ(Value(after, "luxpose_predictions_total{camera=\"acteck\",range=\"2\"}"), 5);
  EXPECT_EQ(
      Value(after, "luxpose_prediction_rejections_total{reason=\"outside_depth_span\"}"),
      1);
  EXPECT_EQ(
      Value(after, "luxpose_prediction_rejections_total{reason=\"outside_lux_span\"}"),
      1);
  EXPECT_NEAR(
      Value(after,
            "luxpose_model_holdout_mae_meters{camera=\"acteck\",model=\"ranged\",version="
            "\"1\"}"),
      0.004027, 5e-7);
  for (const char* group :
       {"all", "depth_near", "depth_middle", "depth_far", "range_0"}) {
    double coverage =
        Value(after, std::string("luxpose_interval_holdout_coverage_ratio{camera="
                                 "\"acteck\",group=\"") +
                         group + "\",version=\"1\"}");
    EXPECT_GE(coverage, 0.5) << group;
    EXPECT_LE(coverage, 1.0) << group;
  }
  EXPECT_EQ(
      Value(after,
            "luxpose_rpc_duration_seconds_count{method=\"luxpose.v1.PredictionService/"
            "Predict\"}"),
      7);
  EXPECT_EQ(Value(after,
                  "luxpose_rpc_requests_total{code=\"NOT_FOUND\",method=\"luxpose.v1."
                  "PredictionService/Predict\"}"),
            -1);

  // Verifications: one answered 1 mm off its truth, one refused outside the lux span.
  const Sample first = testing::ActeckRun()[0];
  auto answer = client_->Predict(PredictOf(first.measured));
  ASSERT_TRUE(answer.ok());
  v1::VerifyRequest v;
  v.set_camera_id("acteck");
  wire::ToProto(first.measured, v.mutable_measurement());
  v.set_true_z_mm(answer->z_mm() - 1);
  ASSERT_TRUE(client_->Verify(v).ok());
  v.mutable_measurement()->set_lux(5000);
  ASSERT_TRUE(client_->Verify(v).ok());
  after = Scrape();
  const std::string labels = "{alias=\"production\",camera=\"acteck\"";
  EXPECT_EQ(
      Value(after, "luxpose_verifications_total" + labels + ",outcome=\"answered\"}"), 1);
  EXPECT_EQ(
      Value(after, "luxpose_verifications_total" + labels + ",outcome=\"refused\"}"), 1);
  EXPECT_EQ(Value(after, "luxpose_verification_abs_error_meters_count" + labels + "}"),
            1);
  EXPECT_NEAR(Value(after, "luxpose_verification_abs_error_meters_sum" + labels + "}"),
              0.001, 1e-9);
  EXPECT_EQ(
      Value(after, "luxpose_verification_intervals_total" + labels + ",held=\"true\"}"),
      1);  // ±10 mm holds 5 mm
  EXPECT_NEAR(Value(after, "luxpose_verification_promised_mae_meters" + labels + "}"),
              0.004027, 5e-7);

  t.set_activate(true);
  ASSERT_TRUE(client_->Train(t).ok());
  EXPECT_EQ(Value(Scrape(), "luxpose_production_version{camera=\"acteck\"}"), 2);
}

// Serves every kind of request, then checks one scrape with promtool and the deployment
// files against it.
TEST_F(MetricsTest, ExpositionPassesPromtoolAndFeedsTheDashboard) {
  rig::RigScene scene;
  ASSERT_TRUE(client_->RegisterCamera(testing::RigCamera("acteck")).ok());
  v1::RunHeader h;
  h.set_camera_id("acteck");
  ASSERT_TRUE(client_->UploadRun(h, testing::ActeckRun()).ok());
  v1::TrainRequest t;
  t.set_camera_id("acteck");
  ASSERT_TRUE(client_->Train(t).ok());
  ASSERT_TRUE(client_->Predict(PredictOf(testing::ActeckRun()[0].measured)).ok());
  EXPECT_FALSE(client_->Predict(PredictOf({-12, 30, 5000, 230})).ok());
  cv::RNG rng(1);
  std::vector<uchar> png;
  cv::imencode(".png", rig::RenderFrame(scene, {-7, 33, 600}, {150}, rng), png);
  v1::FramePredictRequest f;
  f.set_camera_id("acteck");
  f.mutable_frame()->set_encoded(std::string(png.begin(), png.end()));
  f.set_lux(150);
  ASSERT_TRUE(client_->PredictFrame(f).ok());
  v1::VerifyRequest v;
  v.set_camera_id("acteck");
  wire::ToProto(testing::ActeckRun()[0].measured, v.mutable_measurement());
  v.set_true_z_mm(testing::ActeckRun()[0].true_z_mm);
  ASSERT_TRUE(client_->Verify(v).ok());

  std::string scrape = Scrape();
  ASSERT_GT(Value(scrape, "luxpose_frames_processed_total{result=\"found\"}"), 0);
  std::string file = (dir_.path() / "scrape.txt").string();
  std::ofstream(file) << scrape;
  ASSERT_EQ(std::system("command -v promtool > /dev/null"), 0)
      << "promtool is missing: scripts/setup installs Debian's prometheus package";
  std::string out = (dir_.path() / "promtool.txt").string();
  int promtool = std::system(
      ("promtool check metrics < '" + file + "' > '" + out + "' 2>&1").c_str());
  std::ifstream report(out);
  std::string text((std::istreambuf_iterator<char>(report)), {});
  EXPECT_EQ(promtool, 0) << text;
  EXPECT_TRUE(text.empty()) << "promtool lint: " << text;

  std::string check = std::string("python3 ") + LUXPOSE_SOURCE_DIR +
                      "/deploy/check_dashboard.py " + LUXPOSE_SOURCE_DIR + "/deploy '" +
                      file + "'";
  EXPECT_EQ(std::system(check.c_str()), 0);
}

}  // namespace
}  // namespace luxpose
