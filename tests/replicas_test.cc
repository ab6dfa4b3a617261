// Several servers on one PostgreSQL database (started by scripts/with-postgres): a model
// change made through one reaches the others, which serve it from memory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

#include "client/client.h"
#include "storage/database.h"
#include "tests/test_support.h"

namespace luxpose {
namespace {

using Clock = std::chrono::steady_clock;

class ReplicasTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* url = std::getenv("LUXPOSE_TEST_PG_URL");
    if (url == nullptr || *url == 0) {
      if (std::getenv("LUXPOSE_REQUIRE_PG"))
        FAIL() << "LUXPOSE_REQUIRE_PG is set but LUXPOSE_TEST_PG_URL is not";
      GTEST_SKIP() << "no PostgreSQL: set LUXPOSE_TEST_PG_URL (scripts/test does)";
    }
    admin_url_ = url;
    schema_ = "r" + std::to_string(::getpid());
    auto admin = storage::Database::Open(admin_url_);
    ASSERT_TRUE(admin.ok()) << admin.status().ToString();
    ASSERT_TRUE(admin
                    ->Exec("DROP SCHEMA IF EXISTS " + schema_ +
                           " CASCADE; CREATE SCHEMA " + schema_)
                    .ok());
    // The application name tells this test's connections from those of tests running
    // alongside on the same cluster.
    db_ = admin_url_ + "?options=-csearch_path%3D" + schema_ +
          "&application_name=" + schema_;
  }
  void TearDown() override {
    if (schema_.empty()) return;
    auto admin = storage::Database::Open(admin_url_);
    if (admin.ok()) (void)admin->Exec("DROP SCHEMA IF EXISTS " + schema_ + " CASCADE");
  }

  std::string admin_url_, schema_, db_;
};

v1::PredictRequest Request() {
  v1::PredictRequest req;
  req.set_camera_id("cam");
  req.mutable_measurement()->set_x_mm(-10.7);
  req.mutable_measurement()->set_y_mm(33.3);
  req.mutable_measurement()->set_z_mm(560);
  req.mutable_measurement()->set_lux(180);
  return req;
}

// Registers camera "cam" (ranges 165,200) and uploads the bundled run to it.
void AddActeckCamera(Client& client) {
  v1::RegisterCameraRequest reg;
  reg.mutable_camera()->set_id("cam");
  for (double x : {165.0, 200.0}) reg.mutable_camera()->add_boundaries_lux(x);
  ASSERT_TRUE(client.RegisterCamera(reg).ok());
  v1::RunHeader h;
  h.set_camera_id("cam");
  ASSERT_TRUE(client.UploadRun(h, testing::ActeckRun()).ok());
}

// How long until `client` answers Predict with `version` (at most `limit`).
std::chrono::milliseconds UntilServed(Client& client, int64_t version,
                                      Clock::time_point since,
                                      std::chrono::milliseconds limit) {
  while (Clock::now() - since < limit) {
    auto p = client.Predict(Request());
    if (p.ok() && p->version() == version) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - since);
}

TEST_F(ReplicasTest, AMoveThroughOneReplicaReachesTheOthersWithinASecond) {
  testing::ServerProcess a(db_), b(db_), c(db_);
  ASSERT_FALSE(a.address().empty() || b.address().empty() || c.address().empty());
  Client ca(ClientOptions{a.address()}), cb(ClientOptions{b.address()}),
      cc(ClientOptions{c.address()});

  ASSERT_NO_FATAL_FAILURE(AddActeckCamera(ca));
  v1::TrainRequest t;
  t.set_camera_id("cam");
  ASSERT_TRUE(ca.Train(t).ok());  // version 1, production: the camera's first
  // Propagation counts from A's answer: how long training takes is not this test's.
  auto first = Clock::now();
  auto first_b = UntilServed(cb, 1, first, std::chrono::milliseconds(5000));
  auto first_c = UntilServed(cc, 1, first, std::chrono::milliseconds(5000));
  ASSERT_LT(first_b.count(), 5000) << "B never served the first version";
  ASSERT_LT(first_c.count(), 5000) << "C never served the first version";

  // B's WatchModels stream reports the version made and the move made through A.
  grpc::ClientContext watch_ctx;
  watch_ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  auto watch_stub = v1::ModelService::NewStub(cb.channel());
  v1::WatchModelsRequest watch_req;
  watch_req.set_camera_id("cam");
  auto watch = watch_stub->WatchModels(&watch_ctx, watch_req);
  v1::ModelEvent event;
  while (watch->Read(&event) && event.kind() != v1::ModelEvent::SYNCED) {
  }
  ASSERT_EQ(event.kind(), v1::ModelEvent::SYNCED);
  std::optional<v1::ModelEvent> seen, created;
  std::thread watcher([&] {
    v1::ModelEvent e;
    while (watch->Read(&e)) {
      if (e.kind() == v1::ModelEvent::VERSION_CREATED && !seen) created = e;
      if (e.kind() == v1::ModelEvent::ALIAS_MOVED) {
        seen = e;
        break;
      }
    }
  });

  auto v2 = ca.Train(t);  // not activated: production stays at 1 everywhere
  ASSERT_TRUE(v2.ok());
  ASSERT_EQ(v2->version(), 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(cb.Predict(Request())->version(), 1);

  auto moved = Clock::now();
  ASSERT_TRUE(ca.ActivateModel("cam", 2).ok());
  auto lag_b = UntilServed(cb, 2, moved, std::chrono::milliseconds(3000));
  auto lag_c = UntilServed(cc, 2, moved, std::chrono::milliseconds(3000));
  EXPECT_LT(lag_b.count(), 1000);
  EXPECT_LT(lag_c.count(), 1000);
  watcher.join();
  watch_ctx.TryCancel();
  ASSERT_TRUE(created.has_value()) << "B's WatchModels did not report version 2";
  EXPECT_EQ(created->version(), 2);
  ASSERT_TRUE(seen.has_value()) << "B's WatchModels did not report the move";
  EXPECT_EQ(seen->alias(), "production");
  EXPECT_EQ(seen->version(), 2);
  EXPECT_EQ(seen->previous_version(), 1);
  // And back: a rollback through C reaches A and B.
  auto back = Clock::now();
  ASSERT_TRUE(cc.RollbackModel("cam").ok());
  auto lag_a = UntilServed(ca, 1, back, std::chrono::milliseconds(3000));
  auto lag_b2 = UntilServed(cb, 1, back, std::chrono::milliseconds(3000));
  EXPECT_LT(lag_a.count(), 1000);
  EXPECT_LT(lag_b2.count(), 1000);
  // Every server's feed connection is cut, and production moves meanwhile: on
  // reconnecting, each resyncs from the store, so the move is not lost.
  {
    auto admin = storage::Database::Open(admin_url_);
    ASSERT_TRUE(admin.ok());
    auto cut = admin->Prepare(
        "SELECT COUNT(pg_terminate_backend(pid)) FROM pg_stat_activity WHERE query = "
        "'LISTEN luxpose_models' AND application_name = '" +
        schema_ + "'");
    ASSERT_TRUE(cut.ok() && cut->Step());
    EXPECT_EQ(cut->Int(0), 3);
  }
  auto cut_at = Clock::now();
  ASSERT_TRUE(ca.ActivateModel("cam", 2).ok());
  auto resync_b = UntilServed(cb, 2, cut_at, std::chrono::milliseconds(5000));
  auto resync_c = UntilServed(cc, 2, cut_at, std::chrono::milliseconds(5000));
  EXPECT_LT(resync_b.count(), 5000) << "B did not resync after losing its feed";
  EXPECT_LT(resync_c.count(), 5000) << "C did not resync after losing its feed";
  EXPECT_NE(b.Log().find("reconnecting"), std::string::npos) << b.Log();
  // The feed's metric says it was lost, and that it listens again.
  // It reconnects on its own schedule, after the resync: the gauge is polled.
  if (b.metrics_port() > 0) {
    std::string scrape;
    for (auto until = Clock::now() + std::chrono::seconds(10); Clock::now() < until;
         std::this_thread::sleep_for(std::chrono::milliseconds(100))) {
      scrape = testing::HttpGet(b.metrics_port(), "/metrics");
      if (scrape.find("luxpose_replica_feed_connected 1") != std::string::npos) break;
    }
    EXPECT_NE(scrape.find("luxpose_replica_feed_connected 1"), std::string::npos)
        << scrape;
    const size_t at = scrape.find("\nluxpose_replica_feed_losses_total ");
    ASSERT_NE(at, std::string::npos) << scrape;
    EXPECT_GE(std::atof(scrape.c_str() + at + 35), 1) << scrape;
  }
  std::cout << "after every feed was cut: B served the move after " << resync_b.count()
            << " ms, C after " << resync_c.count() << " ms\n";
  std::cout << "propagation lag: first version to B " << first_b.count() << " ms, to C "
            << first_c.count() << " ms; activate on A, served by B after "
            << lag_b.count() << " ms and C after " << lag_c.count()
            << " ms; rollback on C, served by A after " << lag_a.count()
            << " ms and B after " << lag_b2.count() << " ms\n";
}

// Predictions counted by a server's /metrics, over all ranges of camera "cam".
int64_t PredictionsServed(const testing::ServerProcess& server) {
  std::string body = testing::HttpGet(server.metrics_port(), "/metrics");
  int64_t total = 0;
  size_t at = 0;
  const std::string series = "luxpose_predictions_total{";
  while ((at = body.find(series, at)) != std::string::npos) {
    size_t end = body.find('\n', at);
    std::string line = body.substr(at, end - at);
    if (line.find("camera=\"cam\"") != std::string::npos)
      total += std::llround(std::stod(line.substr(line.rfind(' ') + 1)));
    at = end;
  }
  return total;
}

// A client balances over three replicas; one is SIGKILLed under load. Not one Predict
// fails (retried on the others), and the load goes on over the two that remain.
TEST_F(ReplicasTest, AReplicaKilledUnderLoadCostsNoPredict) {
  testing::ServerProcess a(db_), b(db_), c(db_);
  Client ca(ClientOptions{a.address()});
  ASSERT_NO_FATAL_FAILURE(AddActeckCamera(ca));
  v1::TrainRequest t;
  t.set_camera_id("cam");
  auto trained = Clock::now();
  ASSERT_TRUE(ca.Train(t).ok());
  for (auto* s : {&a, &b, &c}) {
    Client direct(ClientOptions{s->address()});
    ASSERT_LT(UntilServed(direct, 1, trained, std::chrono::milliseconds(5000)).count(),
              5000);
  }

  Client client(
      ClientOptions{"ipv4:" + a.address() + "," + b.address() + "," + c.address()});
  std::atomic<bool> stop{false};
  std::atomic<int64_t> ok{0}, failed{0};
  std::mutex mu;
  std::string first_error;
  std::vector<std::thread> robots;
  for (int r = 0; r < 4; ++r) {
    robots.emplace_back([&] {
      while (!stop) {
        auto p = client.Predict(Request());
        if (p.ok()) {
          ++ok;
          continue;
        }
        ++failed;
        std::lock_guard lock(mu);
        if (first_error.empty()) first_error = p.status().ToString();
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  int64_t a0 = PredictionsServed(a), b0 = PredictionsServed(b), c0 = PredictionsServed(c);
  b.Kill();
  int64_t ok_at_kill = ok;
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  stop = true;
  for (auto& t : robots) t.join();
  int64_t a1 = PredictionsServed(a), c1 = PredictionsServed(c);

  EXPECT_EQ(failed.load(), 0) << first_error;
  EXPECT_GT(b0, 0) << "the load never reached B before it was killed";
  EXPECT_GT(a1 - a0, 0) << "A took no load after B was killed";
  EXPECT_GT(c1 - c0, 0) << "C took no load after B was killed";
  EXPECT_GT(ok.load(), ok_at_kill) << "the load stopped with B";
  std::cout << "failover: " << ok.load() << " predictions, " << failed.load()
            << " failed. Before B was killed: A " << a0 << ", B " << b0 << ", C " << c0
            << "; after: A " << a1 - a0 << ", C " << c1 - c0 << "\n";
}

// With a maximum connection age the server closes client connections as they age
// (so that clients re-resolve); calls on them keep succeeding across the closes.
TEST(ConnectionAge, CallsSurviveTheServerClosingAgedConnections) {
  testing::TempDir dir;
  testing::ServerProcess server((dir.path() / "luxpose.db").string(),
                                {"--max-connection-age-ms", "200"});
  Client client(ClientOptions{server.address()});
  ASSERT_NO_FATAL_FAILURE(AddActeckCamera(client));
  v1::TrainRequest t;
  t.set_camera_id("cam");
  ASSERT_TRUE(client.Train(t).ok());
  int ok = 0, failed = 0;
  std::string first_error;
  auto until = Clock::now() + std::chrono::milliseconds(1500);
  while (Clock::now() < until) {
    auto p = client.Predict(Request());
    if (p.ok()) {
      ++ok;
    } else if (failed++ == 0) {
      first_error = p.status().ToString();
    }
  }
  EXPECT_EQ(failed, 0) << first_error;
  EXPECT_GT(ok, 100);
  // The age is enforced: the channel's connection is closed (GOAWAY) and made again,
  // so a READY channel does not stay READY for a second.
  ASSERT_TRUE(client.Predict(Request()).ok());
  ASSERT_EQ(client.channel()->GetState(false), GRPC_CHANNEL_READY);
  EXPECT_TRUE(client.channel()->WaitForStateChange(
      GRPC_CHANNEL_READY, std::chrono::system_clock::now() + std::chrono::seconds(1)))
      << "the connection outlived --max-connection-age-ms";
}

// Extrinsics set through one replica reach the other's answers, and a rollback through
// the other reaches the first.
TEST_F(ReplicasTest, ExtrinsicsThroughOneReplicaReachTheOthers) {
  testing::ServerProcess a(db_), b(db_);
  ASSERT_FALSE(a.address().empty() || b.address().empty());
  Client ca(ClientOptions{a.address()}), cb(ClientOptions{b.address()});
  ASSERT_NO_FATAL_FAILURE(AddActeckCamera(ca));
  v1::TrainRequest t;
  t.set_camera_id("cam");
  ASSERT_TRUE(ca.Train(t).ok());
  ASSERT_LT(UntilServed(cb, 1, Clock::now(), std::chrono::milliseconds(5000)).count(),
            5000);

  v1::SetExtrinsicsRequest set;
  set.set_camera_id("cam");
  v1::Extrinsics* e = set.mutable_transform();
  for (double r : {0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0}) e->add_rotation(r);
  e->mutable_translation()->set_x_mm(100);
  auto stored = ca.SetExtrinsics(set);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  auto until = [&](Client& c, bool with) {
    const auto since = Clock::now();
    while (Clock::now() - since < std::chrono::seconds(5)) {
      auto p = c.Predict(Request());
      if (p.ok() && p->has_robot_x_mm() == with) return p;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return c.Predict(Request());
  };
  auto on_b = until(cb, true);
  ASSERT_TRUE(on_b.ok() && on_b->has_robot_x_mm())
      << "B never answered in the robot frame";
  EXPECT_EQ(on_b->extrinsics_id(), stored->extrinsics().id());
  EXPECT_NEAR(on_b->robot_x_mm(), 100 - on_b->y_mm(), 1e-9);  // R maps y onto -x
  ASSERT_TRUE(cb.RollbackExtrinsics("cam").ok());
  auto on_a = until(ca, false);
  ASSERT_TRUE(on_a.ok());
  EXPECT_FALSE(on_a->has_robot_x_mm()) << "A kept the extrinsics B rolled back";
}

}  // namespace
}  // namespace luxpose
