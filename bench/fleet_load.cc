#include "bench/fleet_load.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <memory>
#include <mutex>
#include <thread>

#include "client/client.h"
#include "formats/run_csv.h"
#include "wire/sample.h"

namespace luxpose::bench {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::duration;

// One robot: a PredictStream that sends a measurement on every tick and records how
// long its answer took. A tick that finds the last answer missing is late (not sent).
class RobotStream : public grpc::ClientBidiReactor<v1::PredictRequest, v1::Prediction> {
 public:
  RobotStream(v1::PredictionService::Stub& stub, v1::PredictRequest req)
      : req_(std::move(req)) {
    stub.async()->PredictStream(&ctx_, this);
    StartRead(&answer_);
    StartCall();
  }

  void Tick(Clock::time_point now) {
    {
      std::lock_guard lock(mu_);
      if (done_ || closing_) return;
      if (waiting_) {
        ++late_;
        return;
      }
      waiting_ = writing_ = true;
      sent_at_ = now;
      ++sent_;
    }
    StartWrite(&req_);  // outside the lock: its reactions take it
  }

  void OnWriteDone(bool ok) override {
    if (!ok) Failed("write failed");
    std::lock_guard lock(mu_);
    writing_ = false;
    cv_.notify_all();
  }

  void OnReadDone(bool ok) override {
    if (!ok) return Failed("stream ended");
    {
      std::lock_guard lock(mu_);
      if (recording_) latencies_ns_.push_back((Clock::now() - sent_at_).count());
      waiting_ = false;
    }
    StartRead(&answer_);
  }

  void OnDone(const grpc::Status& s) override {
    std::lock_guard lock(mu_);
    if (!s.ok() && error_.empty())
      error_ = std::to_string(s.error_code()) + " " + s.error_message();
    done_ = true;
    cv_.notify_all();
  }

  // Starts (or stops) keeping latencies, from zero counts.
  void Record(bool on) {
    std::lock_guard lock(mu_);
    recording_ = on;
    if (on) latencies_ns_.clear(), late_ = 0, sent_ = 0;
  }

  struct Figures {
    std::vector<int64_t> latencies_ns;
    int64_t late = 0, sent = 0;
    std::string error;
  };
  Figures Take() {
    std::lock_guard lock(mu_);
    return {latencies_ns_, late_, sent_,
            done_ && error_.empty() ? "stream ended" : error_};
  }
  bool Failing() {
    std::lock_guard lock(mu_);
    return done_ || !error_.empty();
  }

  // Ends the stream once its last write is done, and waits for the server's status.
  void Close() {
    std::unique_lock lock(mu_);
    closing_ = true;
    cv_.wait(lock, [&] { return done_ || !writing_; });
    if (done_) return;
    lock.unlock();
    StartWritesDone();
    lock.lock();
    if (!cv_.wait_for(lock, std::chrono::seconds(10), [&] { return done_; })) {
      ctx_.TryCancel();
      cv_.wait(lock, [&] { return done_; });
    }
  }

 private:
  void Failed(const char* why) {
    std::lock_guard lock(mu_);
    if (error_.empty() && !closing_) error_ = why;
  }

  grpc::ClientContext ctx_;
  v1::PredictRequest req_;
  v1::Prediction answer_;
  std::mutex mu_;
  std::condition_variable cv_;
  Clock::time_point sent_at_;
  bool waiting_ = false, writing_ = false, recording_ = false, done_ = false,
       closing_ = false;
  std::vector<int64_t> latencies_ns_;
  int64_t late_ = 0, sent_ = 0;
  std::string error_;
};

// Ticks every stream once a period, their phases spread evenly over it.
void TickFor(std::vector<std::unique_ptr<RobotStream>>& streams, double hz,
             Clock::time_point until) {
  const auto period =
      std::chrono::duration_cast<Clock::duration>(duration<double>(1 / hz));
  const size_t n = streams.size();
  const Clock::time_point start = Clock::now();
  for (int64_t round = 0;; ++round) {
    for (size_t i = 0; i < n; ++i) {
      const auto due = start + round * period +
                       period * static_cast<int64_t>(i) / static_cast<int64_t>(n);
      if (due >= until) return;
      auto now = Clock::now();
      if (now < due) std::this_thread::sleep_until(due), now = due;
      streams[i]->Tick(now);
    }
  }
}

double Percentile(std::vector<int64_t>& ns, double q) {
  if (ns.empty()) return 0;
  const size_t k = std::min(ns.size() - 1, static_cast<size_t>(q * ns.size()));
  std::nth_element(ns.begin(), ns.begin() + k, ns.end());
  return ns[k] / 1e6;
}

double RssMb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024;
  return 0;
}

struct Step {
  int streams = 0;
  double predictions_per_s = 0, p50_ms = 0, p99_ms = 0;
  int64_t late = 0, sent = 0, errors = 0;
  std::string first_error;
  bool Held(double limit_ms) const {
    return errors == 0 && p99_ms <= limit_ms && late <= sent / 100;
  }
};

Step Measure(std::vector<std::unique_ptr<RobotStream>>& streams, const FleetLoadArgs& a) {
  TickFor(streams, a.hz, Clock::now() + std::chrono::seconds(1));  // warm-up
  for (auto& s : streams) s->Record(true);
  const auto t0 = Clock::now();
  TickFor(streams, a.hz,
          t0 + std::chrono::duration_cast<Clock::duration>(duration<double>(a.seconds)));
  const double elapsed = duration<double>(Clock::now() - t0).count();
  Step step;
  step.streams = static_cast<int>(streams.size());
  std::vector<int64_t> all;
  for (auto& s : streams) {
    s->Record(false);
    auto f = s->Take();
    all.insert(all.end(), f.latencies_ns.begin(), f.latencies_ns.end());
    step.late += f.late, step.sent += f.sent;
    if (s->Failing()) {
      ++step.errors;
      if (step.first_error.empty()) step.first_error = f.error;
    }
  }
  step.predictions_per_s = static_cast<double>(all.size()) / elapsed;
  step.p50_ms = Percentile(all, 0.5);
  step.p99_ms = Percentile(all, 0.99);
  return step;
}

// The fleet's cameras, each with a production version (imported from one trained on
// the bundled run), set up through the first replica.
Status SetUpFleet(Client& client, const FleetLoadArgs& a) {
  const std::string seed = "load-seed";
  if (!client.GetCamera(seed).ok()) {
    v1::RegisterCameraRequest reg;
    reg.mutable_camera()->set_id(seed);
    for (double b : {165.0, 200.0}) reg.mutable_camera()->add_boundaries_lux(b);
    LUXPOSE_RETURN_IF_ERROR(client.RegisterCamera(reg).status());
    LUXPOSE_ASSIGN_OR_RETURN(auto samples, ReadRunCsv(a.csv));
    v1::RunHeader header;
    header.set_camera_id(seed);
    LUXPOSE_RETURN_IF_ERROR(client.UploadRun(header, samples).status());
    v1::TrainRequest train;
    train.set_camera_id(seed);
    LUXPOSE_RETURN_IF_ERROR(client.Train(train).status());
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto listed, client.ListModels(seed));
  if (listed.versions_size() == 0) return Internal("the seed camera has no version");
  LUXPOSE_ASSIGN_OR_RETURN(auto model,
                           client.GetModel(seed, listed.versions(0).version()));
  for (int i = 0; i < a.cameras; ++i) {
    const std::string id = "load-" + std::to_string(i);
    if (client.GetCamera(id).ok()) continue;
    v1::RegisterCameraRequest reg;
    reg.mutable_camera()->set_id(id);
    reg.mutable_camera()->set_cell_id("cell-" + std::to_string(i % 50));
    for (double b : {165.0, 200.0}) reg.mutable_camera()->add_boundaries_lux(b);
    LUXPOSE_RETURN_IF_ERROR(client.RegisterCamera(reg).status());
    LUXPOSE_RETURN_IF_ERROR(client.ImportModel(id, model, true).status());
  }
  return Status::Ok();
}

v1::PredictRequest RequestFor(int camera) {
  v1::PredictRequest req;
  req.set_camera_id("load-" + std::to_string(camera));
  wire::ToProto(Measurement{-10.5, 30.2, 600.0, 180.0}, req.mutable_measurement());
  return req;
}

// Every replica answers for the last camera: the fleet has reached them all.
Status AwaitReplicas(std::vector<std::unique_ptr<Client>>& clients, int cameras) {
  const auto until = Clock::now() + std::chrono::seconds(60);
  for (auto& c : clients) {
    for (;;) {
      auto p = c->Predict(RequestFor(cameras - 1));
      if (p.ok()) break;
      if (Clock::now() > until) return p.status();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  return Status::Ok();
}

// Robot streams spread evenly over the replicas, at most kStreamsPerConnection on one
// connection: a server takes only so many concurrent streams per connection (gRPC's
// default is 100), and robots have connections of their own.
class Connections {
 public:
  static constexpr size_t kStreamsPerConnection = 25;
  explicit Connections(std::vector<std::string> targets) : targets_(std::move(targets)) {}

  // The stub for stream `i`: replica i mod n, a new connection every
  // kStreamsPerConnection streams there.
  v1::PredictionService::Stub& For(size_t i) {
    const size_t slot = i / (kStreamsPerConnection * targets_.size()) * targets_.size() +
                        i % targets_.size();
    while (stubs_.size() <= slot) {
      grpc::ChannelArguments args;
      args.SetInt("luxpose.bench.connection",
                  static_cast<int>(stubs_.size()));  // own one
      stubs_.push_back(v1::PredictionService::NewStub(
          grpc::CreateCustomChannel(targets_[stubs_.size() % targets_.size()],
                                    grpc::InsecureChannelCredentials(), args)));
    }
    return *stubs_[slot];
  }

 private:
  std::vector<std::string> targets_;
  std::vector<std::unique_ptr<v1::PredictionService::Stub>> stubs_;
};

void Print(const Step& s) {
  std::cout << "  " << s.streams << " streams: " << s.predictions_per_s
            << " predictions/s, p50 " << s.p50_ms << " ms, p99 " << s.p99_ms << " ms, "
            << s.late << " late of " << s.sent << ", " << s.errors << " errors"
            << (s.first_error.empty() ? "" : " (" + s.first_error + ")") << "\n"
            << std::flush;
}

}  // namespace

void AddFleetLoadOptions(CLI::App& cmd, FleetLoadArgs& a) {
  cmd.add_option("--target", a.targets, "a replica's address (repeat for each)")
      ->required();
  cmd.add_option("--csv", a.csv, "calibration run of the cameras' model")->required();
  cmd.add_option("--cameras", a.cameras, "cameras registered")->capture_default_str();
  cmd.add_option("--streams", a.streams, "robot streams per step, comma-separated")
      ->delimiter(',');
  cmd.add_option("--hz", a.hz, "measurements per second per robot")
      ->capture_default_str();
  cmd.add_option("--seconds", a.seconds, "measured seconds per step")
      ->capture_default_str();
  cmd.add_option("--p99-ms", a.p99_ms, "the p99 latency limit")->capture_default_str();
  cmd.add_option("--pid", a.server_pids, "a server's pid, for its resident size");
}

int RunFleetLoad(const FleetLoadArgs& a, Results& results) {
  std::vector<std::unique_ptr<Client>> clients;
  for (const std::string& t : a.targets)
    clients.push_back(
        std::make_unique<Client>(ClientOptions{t, std::chrono::minutes(10)}));
  if (Status s = SetUpFleet(*clients[0], a); !s.ok()) return Fail(s);
  if (Status s = AwaitReplicas(clients, a.cameras); !s.ok()) return Fail(s);
  Connections connections(a.targets);

  std::vector<std::unique_ptr<RobotStream>> streams;
  Step held, failed;
  double rss_mb = 0;
  for (int m : a.streams) {
    while (static_cast<int>(streams.size()) < m) {
      const size_t i = streams.size();
      streams.push_back(std::make_unique<RobotStream>(
          connections.For(i), RequestFor(static_cast<int>(i % a.cameras))));
    }
    Step step = Measure(streams, a);
    Print(step);
    if (!step.Held(a.p99_ms)) {
      failed = step;
      break;
    }
    held = step;
    rss_mb = 0;
    for (int pid : a.server_pids) rss_mb = std::max(rss_mb, RssMb(pid));
  }
  for (auto& s : streams) s->Close();
  results.Add("fleet_load_cameras", a.cameras, "");
  results.Add("fleet_load_replicas", static_cast<double>(a.targets.size()), "");
  results.Add("fleet_load_streams", held.streams, "");
  results.Add("fleet_load_predictions_per_s", held.predictions_per_s, "1/s");
  results.Add("fleet_load_p50_ms", held.p50_ms, "ms");
  results.Add("fleet_load_p99_ms", held.p99_ms, "ms");
  results.Add("fleet_load_server_rss_mb", rss_mb, "MB");
  if (failed.streams > 0) {
    results.Add("fleet_load_failed_at_streams", failed.streams, "");
    results.Add("fleet_load_failed_p99_ms", failed.p99_ms, "ms");
  }
  results.Save();
  return 0;
}

}  // namespace luxpose::bench
