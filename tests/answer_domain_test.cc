// Where a version answers, through a real server and the CLI: one rail answers only
// where in the image it saw the marker, rails at the workspace's corners trained
// together widen that to the workspace, and every range says how far its light and
// depth reach.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "client/client.h"
#include "model/test_data.h"
#include "tests/test_support.h"
#include "wire/sample.h"

namespace luxpose {
namespace {

using testdata::Rail;

// What the synthetic rail's tracker reads at a true position (model/test_data.h,
// without its noise).
Measurement Read(double x, double y, double z, double lux) {
  return {x, y, z + 2e-4 * z * z + 0.05 * lux, lux};
}

class AnswerDomainTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<testing::ServerProcess>((dir_.path() / "l.db").string());
    ASSERT_FALSE(server_->address().empty()) << "the server did not start";
    client_ = std::make_unique<Client>(ClientOptions{server_->address()});
    v1::RegisterCameraRequest reg;
    reg.mutable_camera()->set_id("cell");
    ASSERT_TRUE(client_->RegisterCamera(reg).ok());
  }
  void Upload(const std::vector<Sample>& run) {
    v1::RunHeader h;
    h.set_camera_id("cell");
    ASSERT_TRUE(client_->UploadRun(h, run).ok());
  }
  v1::ModelVersion Train() {
    v1::TrainRequest t;
    t.set_camera_id("cell");
    t.set_activate(true);
    auto m = client_->Train(t);
    EXPECT_TRUE(m.ok()) << m.status().ToString();
    return m.ok() ? *m : v1::ModelVersion();
  }
  Result<v1::Prediction> Predict(const Measurement& m) {
    v1::PredictRequest req;
    req.set_camera_id("cell");
    wire::ToProto(m, req.mutable_measurement());
    return client_->Predict(req);
  }
  nlohmann::json Plan() {
    auto r = testing::RunCtl(server_->address(),
                             {"--json", "plan", "cell", "--x-mm", "-60,60", "--y-mm",
                              "-40,40", "--z-mm", "240,1040", "--lux", "45,300"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  }

  testing::TempDir dir_;
  std::unique_ptr<testing::ServerProcess> server_;
  std::unique_ptr<Client> client_;
};

TEST_F(AnswerDomainTest, OneRailAnswersOnlyWhereInTheImageItSawTheMarker) {
  Upload(Rail(0, 0, 0, 11));
  const v1::ModelVersion v = Train();
  for (const auto& f : v.features()) EXPECT_TRUE(f != "x" && f != "y") << f;
  // 4 mm off the rail is 0.0033 of the image at 1000 mm (measured 1208), inside; at
  // 450 mm (measured 498) it is 0.008, where no run saw the marker.
  auto far = Predict(Read(4, 0, 1000, 150));
  ASSERT_TRUE(far.ok()) << far.status().ToString();
  EXPECT_FALSE(far->extrapolated());
  EXPECT_NEAR(far->z_mm(), 1000, 3 * (far->z_hi_mm() - far->z_mm()));
  auto near = Predict(Read(4, 0, 450, 150));
  testing::ExpectStatus(near.status(), Code::kOutOfRange, "in x/z (0.008");
  EXPECT_LT(near.status().message().size(), 600u);
  auto side = Predict(Read(0, 25, 600, 150));
  testing::ExpectStatus(side.status(), Code::kOutOfRange, "in y/z (");
  v1::PredictRequest anyway;
  anyway.set_camera_id("cell");
  anyway.set_allow_extrapolation(true);
  wire::ToProto(Read(4, 0, 450, 150), anyway.mutable_measurement());
  auto answered = client_->Predict(anyway);
  ASSERT_TRUE(answered.ok());
  EXPECT_TRUE(answered->extrapolated());

  const nlohmann::json plan = Plan();
  std::set<std::string> gaps;
  for (const auto& g : plan["gaps"]) gaps.insert(g["what"]);
  EXPECT_EQ(gaps.count("x/z") + gaps.count("y/z"), 2u) << plan["gaps"];
  // The corners, then the centre under each light range's light that missed some depth.
  int corners = 0;
  for (const auto& r : plan["runs"])
    corners += std::abs(r["x_mm"].get<double>()) == 60 &&
               std::abs(r["y_mm"].get<double>()) == 40;
  EXPECT_EQ(corners, 4) << plan["runs"];
}

TEST_F(AnswerDomainTest, RailsAtTheCornersTrainedTogetherAnswerTheWholeWorkspace) {
  Upload(Rail(0, 0, 0, 11));
  const nlohmann::json plan = Plan();
  uint32_t seed = 21;
  int first_stop = 100;
  for (const auto& r : plan["runs"]) {
    Upload(Rail(r["x_mm"], r["y_mm"], first_stop, seed++, r["lux_from"], r["lux_to"],
                r["z_from_mm"], r["z_to_mm"], r["z_step_mm"]));
    first_stop += 100;
  }
  const v1::ModelVersion v = Train();
  EXPECT_EQ(v.run_ids_size(), 1 + static_cast<int>(plan["runs"].size()));
  ASSERT_GE(v.feature_support_size(), 2);
  EXPECT_TRUE(v.feature_support(0).identifiable()) << v.feature_support(0).note();
  // Off the rail, near and far, at either side of the image: answered, and true.
  struct Truth {
    double x, y, z, lux;
  };
  for (const Truth& t :
       {Truth{55, -35, 260, 80}, Truth{-58, 38, 1000, 250}, Truth{30, 20, 600, 150}}) {
    auto p = Predict(Read(t.x, t.y, t.z, t.lux));
    ASSERT_TRUE(p.ok()) << t.x << "," << t.y << "," << t.z << ": "
                        << p.status().ToString();
    EXPECT_FALSE(p->extrapolated());
    EXPECT_LE(p->z_lo_mm(), t.z) << t.x << "," << t.y << "," << t.z;
    EXPECT_GE(p->z_hi_mm(), t.z) << t.x << "," << t.y << "," << t.z;
  }
  EXPECT_TRUE(Plan()["gaps"].empty()) << Plan()["gaps"];
}

TEST_F(AnswerDomainTest, EveryRangeSaysHowFarItsLightAndDepthReach) {
  Upload(Rail(0, 0, 0, 11));
  const v1::ModelVersion v = Train();
  for (const auto& r : v.ranges()) {
    if (!r.has_fit()) continue;
    ASSERT_TRUE(r.has_lux_low() && r.has_lux_high() && r.has_z_near() && r.has_z_far());
    for (const v1::EdgeCheck& e : {r.lux_low(), r.lux_high(), r.z_near(), r.z_far()}) {
      EXPECT_LE(e.covered(), e.held_out());
      if (!e.passed()) continue;
      EXPECT_GT(e.tested(), 0);
    }
    EXPECT_LE(r.lux_low().reach(), r.fit().lux_min());
    EXPECT_GE(r.lux_high().reach(), r.fit().lux_max());
    EXPECT_GE(r.lux_low().reach(), r.lux_lo());
    EXPECT_GE(r.z_far().reach(), r.fit().measured_z_max_mm());
  }
  auto show =
      testing::RunCtl(server_->address(), {"--json", "models", "show", "cell", "1"});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  const nlohmann::json j = nlohmann::json::parse(show.out);
  // All of it in one place as well.
  const nlohmann::json& tested = j["tested_domain"];
  EXPECT_EQ(tested["image"]["x_over_z"].size(), 2u) << tested;
  EXPECT_EQ(tested["features"].size(), 4u) << tested;
  ASSERT_FALSE(tested["ranges"].empty()) << tested;
  EXPECT_TRUE(tested["ranges"][0].contains("answers_z_mm")) << tested;
  for (const auto& r : j["ranges"]) {
    if (!r.contains("answers_lux")) continue;
    EXPECT_TRUE(r["lux_edges"]["low"].contains("reach")) << r;
    EXPECT_TRUE(r["z_edges"]["far"].contains("passed")) << r;
    EXPECT_TRUE(r["image_span"]["x_over_z"].is_array()) << r;
    EXPECT_EQ(r["answers_z_mm"].size(), 2u);
  }
}

}  // namespace
}  // namespace luxpose
