// Graceful shutdown of a real server: SIGTERM turns health NOT_SERVING, refuses new
// calls, lets a call in flight finish, closes the database and exits 0.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "client/client.h"
#include "tests/test_support.h"

namespace luxpose {
namespace {

namespace fs = std::filesystem;

TEST(Shutdown, SigtermDrainsFinishesInFlightCallsAndExitsCleanly) {
  testing::TempDir dir;
  std::string db = (dir.path() / "luxpose.db").string();
  testing::ServerProcess server(db,
                                {"--drain-ms", "1500", "--shutdown-grace-ms", "8000"});
  Client client(ClientOptions{server.address(), std::chrono::milliseconds(15000)});
  v1::RegisterCameraRequest reg;
  reg.mutable_camera()->set_id("acteck");
  ASSERT_TRUE(client.RegisterCamera(reg).ok());
  ASSERT_EQ(*client.Health(), "SERVING");

  // A calibration run in flight: the header and half the samples are sent.
  auto samples = testing::ActeckRun();
  v1::CalibrationService::Stub stub(client.channel());
  grpc::ClientContext ctx;
  v1::UploadRunResponse resp;
  auto writer = stub.UploadRun(&ctx, &resp);
  v1::UploadRunRequest msg;
  msg.mutable_header()->set_camera_id("acteck");
  ASSERT_TRUE(writer->Write(msg));
  auto batch = [&](size_t from, size_t to) {
    v1::UploadRunRequest m;
    for (size_t i = from; i < to; ++i) {
      v1::Sample* p = m.mutable_samples()->add_samples();
      p->set_measured_x_mm(samples[i].measured.x_mm);
      p->set_measured_y_mm(samples[i].measured.y_mm);
      p->set_measured_z_mm(samples[i].measured.z_mm);
      p->set_lux(samples[i].measured.lux);
      p->set_true_z_mm(samples[i].true_z_mm);
    }
    return m;
  };
  ASSERT_TRUE(writer->Write(batch(0, 20)));

  server.Terminate();
  // While it drains, health says NOT_SERVING (calls are still taken).
  std::string health;
  for (int i = 0; i < 50 && health != "NOT_SERVING"; ++i) {
    auto h = client.Health();
    health = h.ok() ? *h : h.status().ToString();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(health, "NOT_SERVING");
  // After the drain, new calls are refused.
  std::this_thread::sleep_for(std::chrono::milliseconds(1800));
  Client late(ClientOptions{server.address(), std::chrono::milliseconds(2000)});
  v1::RegisterCameraRequest late_reg;
  late_reg.mutable_camera()->set_id("late");
  auto refused = late.RegisterCamera(late_reg);
  ASSERT_FALSE(refused.ok());
  // A new call finds the port closed (UNAVAILABLE) or is cancelled on arrival.
  EXPECT_TRUE(refused.status().code() == Code::kUnavailable ||
              refused.status().code() == Code::kCancelled)
      << refused.status().ToString();

  // The call in flight still completes and is stored.
  ASSERT_TRUE(writer->Write(batch(20, samples.size())));
  v1::UploadRunRequest end;
  end.mutable_end()->set_samples_sent(static_cast<int64_t>(samples.size()));
  ASSERT_TRUE(writer->Write(end));
  writer->WritesDone();
  grpc::Status done = writer->Finish();
  ASSERT_TRUE(done.ok()) << done.error_message();
  EXPECT_EQ(resp.accepted(), 41);

  EXPECT_EQ(server.Wait(), 0);
  // Closed cleanly: the last connection checkpointed and removed the WAL.
  EXPECT_FALSE(fs::exists(db + "-wal") && fs::file_size(db + "-wal") > 0);
  testing::ServerProcess again(db);
  Client after(ClientOptions{again.address()});
  auto runs = after.ListRuns("acteck");
  ASSERT_TRUE(runs.ok());
  ASSERT_EQ(runs->runs_size(), 1);
  EXPECT_EQ(runs->runs(0).samples(), 41);
  EXPECT_EQ(after.GetCamera("late").status().code(), Code::kNotFound);
}

}  // namespace
}  // namespace luxpose
