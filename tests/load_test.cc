// A bounded load on a real server: many robot callers on Predict for a fixed time while
// an operator uploads and trains. No errors but the expected ones; p99 printed. The
// loop is bounded in count and time and ends by itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "client/client.h"
#include "tests/test_support.h"
#include "wire/sample.h"

namespace luxpose {
namespace {

TEST(Load, RobotsPredictWhileAnOperatorUploadsAndTrains) {
  testing::TempDir dir;
  testing::ServerProcess server((dir.path() / "luxpose.db").string());
  Client admin(ClientOptions{server.address()});
  v1::RegisterCameraRequest reg;
  reg.mutable_camera()->set_id("cam");
  for (double b : {165.0, 200.0}) reg.mutable_camera()->add_boundaries_lux(b);
  ASSERT_TRUE(admin.RegisterCamera(reg).ok());
  v1::RunHeader h;
  h.set_camera_id("cam");
  ASSERT_TRUE(admin.UploadRun(h, testing::ActeckRun()).ok());
  v1::TrainRequest t;
  t.set_camera_id("cam");
  ASSERT_TRUE(admin.Train(t).ok());

  constexpr int kRobots = 16;
  constexpr int kMaxPerRobot = 20'000;
  const auto kDuration = std::chrono::seconds(3);
  const auto samples = testing::ActeckRun();
  std::atomic<int64_t> errors{0}, answered{0};
  std::mutex mu;
  std::vector<double> latencies_us;
  auto deadline = std::chrono::steady_clock::now() + kDuration;

  std::vector<std::thread> robots;
  for (int r = 0; r < kRobots; ++r) {
    robots.emplace_back([&, r] {
      Client robot(ClientOptions{server.address()});
      std::vector<double> mine;
      for (int i = 0; i < kMaxPerRobot && std::chrono::steady_clock::now() < deadline;
           ++i) {
        const Sample& s = samples[(r + i) % samples.size()];
        v1::PredictRequest req;
        req.set_camera_id("cam");
        wire::ToProto(s.measured, req.mutable_measurement());
        auto start = std::chrono::steady_clock::now();
        auto p = robot.Predict(req);
        mine.push_back(std::chrono::duration<double, std::micro>(
                           std::chrono::steady_clock::now() - start)
                           .count());
        if (p.ok()) {
          ++answered;
        } else {
          ++errors;
        }
      }
      std::lock_guard lock(mu);
      latencies_us.insert(latencies_us.end(), mine.begin(), mine.end());
    });
  }
  int uploads = 0, trainings = 0, operator_errors = 0;
  std::thread op([&] {
    Client operator_client(ClientOptions{server.address()});
    std::vector<Sample> run;
    for (int k = 0; k < 50; ++k) run.insert(run.end(), samples.begin(), samples.end());
    while (std::chrono::steady_clock::now() < deadline && uploads < 20) {
      operator_errors += !operator_client.UploadRun(h, run).ok();
      ++uploads;
      v1::TrainRequest train;
      train.set_camera_id("cam");
      train.set_activate(true);
      operator_errors += !operator_client.Train(train).ok();
      ++trainings;
    }
  });
  for (auto& r : robots) r.join();
  op.join();

  ASSERT_FALSE(latencies_us.empty());
  std::sort(latencies_us.begin(), latencies_us.end());
  auto pct = [&](double q) {
    return latencies_us[static_cast<size_t>(q * (latencies_us.size() - 1))];
  };
  std::cout << kRobots << " robots, " << answered << " predictions in about "
            << kDuration.count() << " s (" << errors
            << " errors), while the operator ran " << uploads << " uploads of "
            << 50 * samples.size() << " samples and " << trainings << " trainings ("
            << operator_errors << " errors); latency p50 " << pct(0.5) << " us, p99 "
            << pct(0.99) << " us\n";
  EXPECT_EQ(errors, 0);
  EXPECT_EQ(operator_errors, 0);
  EXPECT_GT(answered, 1000);
  EXPECT_GE(trainings, 1);
  EXPECT_GT(admin.GetCamera("cam")->serving_version(), 1);
}

}  // namespace
}  // namespace luxpose
