// Crash safety: a real server killed with SIGKILL at seeded random moments during large
// streamed uploads and during training, restarted every time. After each kill the file
// passes PRAGMA integrity_check, no partial run is visible, every run acknowledged
// before the kill is intact, and production either stayed or moved completely.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <map>
#include <random>
#include <thread>

#include "client/client.h"
#include "tests/test_support.h"

namespace luxpose {
namespace {

struct DbState {
  std::string integrity;
  std::map<int64_t, std::pair<int64_t, int64_t>>
      runs;  // id -> (declared, actual samples)
  // Runs whose upload was cut short, written in part: invisible, deleted on open.
  int64_t incomplete_runs = 0;
  int64_t incomplete_samples = 0;
  int64_t production = 0;
  int64_t production_range_rows = 0;  // range_models rows of the production version
  int64_t production_figure_rows = 0;
};

DbState ReadDb(const std::string& path) {
  DbState st;
  sqlite3* db = nullptr;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  auto query = [&](const std::string& sql, auto&& row) {
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr);
    while (s && sqlite3_step(s) == SQLITE_ROW) row(s);
    sqlite3_finalize(s);
  };
  query("PRAGMA integrity_check", [&](sqlite3_stmt* s) {
    st.integrity += reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
  });
  query(
      "SELECT r.id, r.sample_count, (SELECT COUNT(*) FROM samples s WHERE s.run_id = "
      "r.id) "
      "FROM runs r WHERE r.complete = 1",
      [&](sqlite3_stmt* s) {
        st.runs[sqlite3_column_int64(s, 0)] = {sqlite3_column_int64(s, 1),
                                               sqlite3_column_int64(s, 2)};
      });
  query(
      "SELECT COUNT(*), (SELECT COUNT(*) FROM samples s JOIN runs r ON s.run_id = r.id "
      "WHERE r.complete = 0) FROM runs WHERE complete = 0",
      [&](sqlite3_stmt* s) {
        st.incomplete_runs = sqlite3_column_int64(s, 0);
        st.incomplete_samples = sqlite3_column_int64(s, 1);
      });
  query("SELECT version FROM aliases WHERE camera_id = 'cam' AND name = 'production'",
        [&](sqlite3_stmt* s) { st.production = sqlite3_column_int64(s, 0); });
  std::string v = std::to_string(st.production);
  query("SELECT COUNT(*) FROM range_models WHERE camera_id = 'cam' AND version = " + v,
        [&](sqlite3_stmt* s) { st.production_range_rows = sqlite3_column_int64(s, 0); });
  query("SELECT COUNT(*) FROM version_figures WHERE camera_id = 'cam' AND version = " + v,
        [&](sqlite3_stmt* s) { st.production_figure_rows = sqlite3_column_int64(s, 0); });
  sqlite3_close(db);
  return st;
}

// A long synthetic rail run: 40 stops repeated, in all light.
std::vector<Sample> BigRun(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-1, 1), light(40, 310);
  std::vector<Sample> out(n);
  for (size_t i = 0; i < n; ++i) {
    Sample& s = out[i];
    s.stop = static_cast<int32_t>(i % 40);
    s.true_z_mm = 250 + 10.0 * (i % 40);
    double lux = light(rng);
    s.measured = {noise(rng), noise(rng), 1.2 * s.true_z_mm + 0.05 * lux + noise(rng),
                  lux};
  }
  return out;
}

class CrashTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = (dir_.path() / "luxpose.db").string();
    testing::ServerProcess server(db_);
    Client client(ClientOptions{server.address()});
    v1::RegisterCameraRequest reg;
    reg.mutable_camera()->set_id("cam");
    reg.mutable_camera()->set_min_samples_per_range(8);
    ASSERT_TRUE(client.RegisterCamera(reg).ok());
    v1::RunHeader h;
    h.set_camera_id("cam");
    auto first = client.UploadRun(h, testing::ActeckRun());
    ASSERT_TRUE(first.ok());
    acknowledged_[first->run_id()] = first->accepted();
    v1::TrainRequest t;
    t.set_camera_id("cam");
    t.set_method("fixed");  // 3 ranges: the row counts checked below
    ASSERT_TRUE(client.Train(t).ok());
  }

  void ExpectConsistent(int kill, int64_t production_before, bool may_move) {
    DbState st = ReadDb(db_);
    EXPECT_EQ(st.integrity, "ok") << "kill " << kill;
    for (const auto& [id, counts] : st.runs) {
      EXPECT_EQ(counts.first, counts.second)
          << "kill " << kill << ": run " << id << " is partial";
    }
    for (const auto& [id, count] : acknowledged_) {
      ASSERT_TRUE(st.runs.count(id))
          << "kill " << kill << ": acknowledged run " << id << " lost";
      EXPECT_EQ(st.runs[id].second, count) << "kill " << kill << ": run " << id;
    }
    if (!may_move) {
      EXPECT_EQ(st.production, production_before) << "kill " << kill;
    }
    EXPECT_GE(st.production, production_before) << "kill " << kill;
    // Whichever version production names, all of it is there (3 ranges + simple, 5
    // figures).
    EXPECT_EQ(st.production_range_rows, 4) << "kill " << kill;
    EXPECT_EQ(st.production_figure_rows, 5) << "kill " << kill;
  }

  testing::GrpcInitialized grpc_;  // the uploads' clients live on worker threads
  testing::TempDir dir_;
  std::string db_;
  std::map<int64_t, int64_t> acknowledged_;
};

TEST_F(CrashTest, KilledDuringLargeUploadsLosesNothingAcknowledged) {
  std::mt19937 rng(20261212);
  const auto run = BigRun(150'000, 1);
  // Kill moments are drawn up to 1.3 times what one whole upload takes on this machine,
  // so that some kills land before the commit, some during, and some after.
  int upload_ms = 0;
  {
    testing::ServerProcess server(db_);
    Client client(ClientOptions{server.address()});
    v1::RunHeader h;
    h.set_camera_id("cam");
    auto start = std::chrono::steady_clock::now();
    auto r = client.UploadRun(h, run);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    upload_ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                     std::chrono::steady_clock::now() - start)
                                     .count());
    acknowledged_[r->run_id()] = r->accepted();
  }
  int kills = 0, acked = 0, partial = 0;
  for (int i = 0; i < 20; ++i) {
    testing::ServerProcess server(db_);
    ASSERT_FALSE(server.address().empty());
    DbState opened = ReadDb(db_);
    EXPECT_EQ(opened.incomplete_runs, 0) << "kill " << i - 1 << ": not cleaned on open";
    EXPECT_EQ(opened.incomplete_samples, 0) << "kill " << i - 1;
    int64_t production = opened.production;
    std::atomic<int64_t> run_id{0}, accepted{0};
    std::thread upload([&] {
      Client client(ClientOptions{server.address()});
      v1::RunHeader h;
      h.set_camera_id("cam");
      auto r = client.UploadRun(h, run);
      if (r.ok()) {
        run_id = r->run_id();
        accepted = r->accepted();
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(
        std::uniform_int_distribution<int>(0, upload_ms * 13 / 10)(rng)));
    server.Kill();
    ++kills;
    upload.join();
    if (run_id > 0) {
      acknowledged_[run_id] = accepted;
      ++acked;
    }
    ExpectConsistent(i, production, false);
    partial += ReadDb(db_).incomplete_runs > 0;
  }
  // A run committed just before a kill may never have been acknowledged: it is whole,
  // and it is there.
  testing::ServerProcess server(db_);
  Client client(ClientOptions{server.address()});
  auto runs = client.ListRuns("cam");
  ASSERT_TRUE(runs.ok());
  EXPECT_GE(runs->runs_size(), static_cast<int>(acknowledged_.size()));
  std::cout << kills << " kills during uploads of 150000 samples (one upload takes "
            << upload_ms << " ms): " << acked << " acknowledged before their kill, "
            << runs->runs_size() - static_cast<int>(acknowledged_.size())
            << " committed but not acknowledged, the rest rolled back (" << partial
            << " of them left a partial invisible run, deleted on the next start)\n";
}

TEST_F(CrashTest, KilledDuringTrainingMovesProductionCompletelyOrNotAtAll) {
  {
    testing::ServerProcess server(db_);
    Client client(ClientOptions{server.address()});
    v1::RunHeader h;
    h.set_camera_id("cam");
    auto big = client.UploadRun(h, BigRun(60'000, 2));
    ASSERT_TRUE(big.ok());
    acknowledged_[big->run_id()] = big->accepted();
  }
  int train_ms = 0;
  {
    testing::ServerProcess server(db_);
    Client client(ClientOptions{server.address()});
    v1::TrainRequest t;
    t.set_camera_id("cam");
    t.set_method("fixed");  // 3 ranges: the row counts checked below
    auto start = std::chrono::steady_clock::now();
    ASSERT_TRUE(client.Train(t).ok());
    train_ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                    std::chrono::steady_clock::now() - start)
                                    .count());
  }
  std::mt19937 rng(1212);
  int kills = 0, trained = 0;
  for (int i = 0; i < 20; ++i) {
    testing::ServerProcess server(db_);
    ASSERT_FALSE(server.address().empty());
    DbState opened = ReadDb(db_);
    EXPECT_EQ(opened.incomplete_runs, 0) << "kill " << i - 1 << ": not cleaned on open";
    EXPECT_EQ(opened.incomplete_samples, 0) << "kill " << i - 1;
    int64_t production = opened.production;
    std::atomic<bool> done{false};
    std::thread train([&] {
      Client client(ClientOptions{server.address()});
      v1::TrainRequest t;
      t.set_camera_id("cam");
      t.set_method("fixed");  // 3 ranges: the row counts checked below
      t.set_activate(true);
      done = client.Train(t).ok();
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(
        std::uniform_int_distribution<int>(0, train_ms * 13 / 10)(rng)));
    server.Kill();
    ++kills;
    train.join();
    trained += done;
    ExpectConsistent(i, production, true);
    if (done) {
      EXPECT_GT(ReadDb(db_).production, production) << "kill " << i;
    }
  }
  std::cout << kills << " kills during training (one training takes " << train_ms
            << " ms); " << trained << " trainings were acknowledged before their kill\n";
}

}  // namespace
}  // namespace luxpose
