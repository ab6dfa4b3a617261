// luxpose-loadgen: RPC figures against a running luxpose-server.
//
//   rpc     Predict and the no-op Echo, unary and streaming, at several calls in flight,
//           interleaved repetition by repetition so both see the same machine.
//   ingest  a calibration run of N samples streamed through UploadRun into the store.
//   fleet   cameras with imported 3-range production models, and stored samples, for a
//           memory figure read from the server process by the caller.
//   fleet-load  robot streams at 30 Hz on PredictStream through several replicas,
//           ramped until latency or errors give out (fleet_load.cc).
//
// Every subcommand appends its results to --out as a JSON list of objects with name,
// value, unit and, where a baseline was measured, baseline and ratio.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "bench/fleet_load.h"
#include "bench/results.h"
#include "bench/synthetic.h"
#include "client/client.h"
#include "formats/run_csv.h"
#include "luxpose/v1/diagnostics_service.grpc.pb.h"
#include "model/median.h"

namespace luxpose::bench {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

// What one measurement of one RPC shape gave.
struct LoadFigures {
  double qps = 0;
  double p50_us = 0;
  double p99_us = 0;
  int64_t errors = 0;
  std::string first_error;
};

double Percentile(std::vector<int64_t>& ns, double q) {
  if (ns.empty()) return 0;
  size_t k = std::min(ns.size() - 1, static_cast<size_t>(q * ns.size()));
  std::nth_element(ns.begin(), ns.begin() + k, ns.end());
  return ns[k] / 1000.0;
}

// Counts completions and latencies during the measured window; calls outside it (warm
// up, drain) are not counted.
class Recorder {
 public:
  explicit Recorder(size_t slots) : latencies_(slots) {}
  void Start(Clock::time_point measure_from, Clock::time_point stop_at) {
    from_ = measure_from;
    stop_ = stop_at;
  }
  bool Running(Clock::time_point now) const { return now < stop_; }
  void Record(size_t slot, Clock::time_point began, Clock::time_point ended, bool ok) {
    if (began < from_ || ended > stop_) return;
    if (!ok) {
      errors_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    latencies_[slot].push_back((ended - began).count());
  }
  void NoteError(const grpc::Status& status) {
    std::lock_guard lock(mu_);
    if (first_error_.empty()) {
      first_error_ = std::to_string(status.error_code()) + " " + status.error_message();
    }
  }
  std::string FirstError() {
    std::lock_guard lock(mu_);
    return first_error_;
  }
  LoadFigures Figures() {
    std::vector<int64_t> all;
    for (auto& l : latencies_) all.insert(all.end(), l.begin(), l.end());
    LoadFigures f;
    f.qps = all.size() / std::chrono::duration<double>(stop_ - from_).count();
    f.p50_us = Percentile(all, 0.50);
    f.p99_us = Percentile(all, 0.99);
    f.errors = errors_.load();
    f.first_error = FirstError();
    return f;
  }

 private:
  Clock::time_point from_, stop_;
  std::vector<std::vector<int64_t>> latencies_;  // one per slot: no lock needed
  std::atomic<int64_t> errors_{0};
  std::mutex mu_;
  std::string first_error_;
};

// Waits until `pending` slots have finished.
class Countdown {
 public:
  explicit Countdown(int n) : n_(n) {}
  void Done() {
    std::lock_guard lock(mu_);
    if (--n_ == 0) cv_.notify_all();
  }
  void Wait() {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [&] { return n_ == 0; });
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  int n_;
};

// kRefused: Predict with a measurement its version refuses (outside its light), to
// price a refusal against an answer; on a stream with continue_on_refusal.
enum class Rpc { kPredict, kEcho, kRefused };

// Whether a call of `rpc` ended as it should: a refusal is OUT_OF_RANGE.
bool AsExpected(Rpc rpc, const grpc::Status& s) {
  return rpc == Rpc::kRefused ? s.error_code() == grpc::StatusCode::OUT_OF_RANGE : s.ok();
}

struct Stubs {
  std::unique_ptr<v1::PredictionService::Stub> prediction;
  std::unique_ptr<v1::DiagnosticsService::Stub> diagnostics;
};

// `inflight` unary calls kept outstanding with the callback API: each completion
// starts the next call from the completion callback.
class UnaryLoad {
 public:
  UnaryLoad(Stubs& stubs, Rpc rpc, const v1::PredictRequest& req, int inflight)
      : stubs_(stubs), rpc_(rpc), req_(req), slots_(inflight), recorder_(inflight) {}

  LoadFigures Run(double warmup_s, double seconds) {
    auto now = Clock::now();
    auto from = now + std::chrono::duration_cast<Clock::duration>(
                          std::chrono::duration<double>(warmup_s));
    recorder_.Start(from, from + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(seconds)));
    Countdown done(static_cast<int>(slots_.size()));
    done_ = &done;
    for (size_t i = 0; i < slots_.size(); ++i) Issue(i);
    done.Wait();
    return recorder_.Figures();
  }

 private:
  struct Slot {
    std::unique_ptr<grpc::ClientContext> ctx;
    v1::Prediction resp;
    Clock::time_point began;
  };

  void Issue(size_t i) {
    Slot& s = slots_[i];
    s.ctx = std::make_unique<grpc::ClientContext>();
    s.resp.Clear();
    s.began = Clock::now();
    auto on_done = [this, i](grpc::Status status) {
      Slot& s = slots_[i];
      auto ended = Clock::now();
      const bool expected = AsExpected(rpc_, status);
      if (!expected) recorder_.NoteError(status);
      recorder_.Record(i, s.began, ended, expected);
      if (recorder_.Running(ended)) {
        Issue(i);
      } else {
        done_->Done();
      }
    };
    if (rpc_ != Rpc::kEcho) {
      stubs_.prediction->async()->Predict(s.ctx.get(), &req_, &s.resp, on_done);
    } else {
      stubs_.diagnostics->async()->Echo(s.ctx.get(), &req_, &s.resp, on_done);
    }
  }

  Stubs& stubs_;
  Rpc rpc_;
  const v1::PredictRequest& req_;
  std::vector<Slot> slots_;
  Recorder recorder_;
  Countdown* done_ = nullptr;
};

// One bidirectional stream keeping up to `window` requests outstanding: a controller
// streaming a camera's positions sends each as it comes and reads the answers, in
// order, as they come back. Latency is from a request's write to its answer.
class StreamSlot : public grpc::ClientBidiReactor<v1::PredictRequest, v1::Prediction> {
 public:
  StreamSlot(Stubs& stubs, Rpc rpc, const v1::PredictRequest& req, int window,
             size_t index, Recorder& recorder, Countdown& done)
      : req_(req), window_(window), index_(index), recorder_(recorder), done_(done) {
    if (rpc != Rpc::kEcho) {
      stubs.prediction->async()->PredictStream(&ctx_, this);
    } else {
      stubs.diagnostics->async()->EchoStream(&ctx_, this);
    }
    StartRead(&resp_);
    MaybeWrite();
    StartCall();
  }

  void OnReadDone(bool ok) override {
    if (!ok) return;  // the stream ended; OnDone follows
    auto ended = Clock::now();
    Clock::time_point began;
    {
      std::lock_guard lock(mu_);
      began = sent_.front();
      sent_.pop_front();
    }
    recorder_.Record(index_, began, ended, true);
    StartRead(&resp_);
    MaybeWrite();
  }
  void OnWriteDone(bool ok) override {
    {
      std::lock_guard lock(mu_);
      writing_ = false;
    }
    if (ok) MaybeWrite();
  }
  void OnDone(const grpc::Status& status) override {
    if (!status.ok()) {
      recorder_.NoteError(status);
      auto now = Clock::now();
      recorder_.Record(index_, now, now, false);
    }
    done_.Done();
  }

 private:
  // Writes the next request if one may go (one write at a time, at most `window`
  // unanswered); once time is up and all are answered, closes the stream.
  void MaybeWrite() {
    enum { kNothing, kWrite, kClose } action = kNothing;
    auto now = Clock::now();
    {
      std::lock_guard lock(mu_);
      if (writing_ || closed_) return;
      if (recorder_.Running(now)) {
        if (static_cast<int>(sent_.size()) < window_) {
          writing_ = true;
          sent_.push_back(now);
          action = kWrite;
        }
      } else if (sent_.empty()) {
        closed_ = true;
        action = kClose;
      }
    }
    if (action == kWrite) StartWrite(&req_);
    if (action == kClose) StartWritesDone();
  }

  grpc::ClientContext ctx_;
  const v1::PredictRequest& req_;
  v1::Prediction resp_;
  const int window_;
  const size_t index_;
  Recorder& recorder_;
  Countdown& done_;
  std::mutex mu_;
  std::deque<Clock::time_point> sent_;  // write times of the unanswered requests
  bool writing_ = false;
  bool closed_ = false;
};

// `inflight` requests outstanding over ceil(inflight / window) streams.
LoadFigures RunStreams(Stubs& stubs, Rpc rpc, const v1::PredictRequest& req, int inflight,
                       int window, double warmup_s, double seconds) {
  int streams = (inflight + window - 1) / window;
  Recorder recorder(streams);
  auto from = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(warmup_s));
  recorder.Start(from, from + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(seconds)));
  Countdown done(streams);
  std::vector<std::unique_ptr<StreamSlot>> slots;
  for (int i = 0; i < streams; ++i) {
    int w = std::min(window, inflight - i * window);
    slots.push_back(std::make_unique<StreamSlot>(stubs, rpc, req, w, i, recorder, done));
  }
  done.Wait();
  return recorder.Figures();
}

// Registers `camera_id` (if new) and gives it a production model trained on `csv`.
Status EnsureTrainedCamera(Client& client, const std::string& camera_id,
                           const std::string& csv) {
  if (client.GetCamera(camera_id).ok()) return Status::Ok();
  v1::RegisterCameraRequest reg;
  reg.mutable_camera()->set_id(camera_id);
  reg.mutable_camera()->set_cell_id("bench");
  for (double b : {165.0, 200.0}) reg.mutable_camera()->add_boundaries_lux(b);
  if (auto c = client.RegisterCamera(reg); !c.ok()) return c.status();
  auto samples = ReadRunCsv(csv);
  if (!samples.ok()) return samples.status();
  v1::RunHeader header;
  header.set_camera_id(camera_id);
  header.set_note("benchmark");
  if (auto up = client.UploadRun(header, *samples); !up.ok()) return up.status();
  v1::TrainRequest train;
  train.set_camera_id(camera_id);
  train.set_activate(true);
  return client.Train(train).status();
}

struct RpcArgs {
  std::string target;
  std::string csv;
  std::vector<int> inflight = {1, 8, 64};
  double seconds = 2;
  double warmup = 0.3;
  int reps = 3;
  int stream_window = 8;
  // Measure the no-op Echo next to Predict (off for servers without it).
  bool noop = true;
};

int RunRpc(const RpcArgs& a, Results& results) {
  Client client(ClientOptions{a.target});
  const std::string camera = "bench-rpc";
  if (Status s = EnsureTrainedCamera(client, camera, a.csv); !s.ok()) return Fail(s);

  Stubs stubs{v1::PredictionService::NewStub(client.channel()),
              v1::DiagnosticsService::NewStub(client.channel())};
  v1::PredictRequest req;
  req.set_camera_id(camera);
  v1::Measurement* m = req.mutable_measurement();
  m->set_x_mm(-10.5);
  m->set_y_mm(33.25);
  m->set_z_mm(560.0);
  m->set_lux(180.0);
  // The same measurement under a light no calibration run saw.
  v1::PredictRequest refused = req;
  refused.mutable_measurement()->set_lux(5000.0);
  v1::PredictRequest refused_in_stream = refused;
  refused_in_stream.set_continue_on_refusal(true);

  struct Shape {
    const char* mode;
    bool stream;
  };
  for (Shape shape : {Shape{"unary", false}, Shape{"stream", true}}) {
    for (int n : a.inflight) {
      std::map<std::string, std::vector<double>> of;
      int64_t errors = 0;
      std::string first_error;
      for (int r = 0; r < a.reps; ++r) {
        for (Rpc rpc : {Rpc::kEcho, Rpc::kPredict, Rpc::kRefused}) {
          if (rpc != Rpc::kPredict && !a.noop) continue;
          const v1::PredictRequest& sent = rpc != Rpc::kRefused ? req
                                           : shape.stream       ? refused_in_stream
                                                                : refused;
          LoadFigures f =
              shape.stream
                  ? RunStreams(stubs, rpc, sent, n, a.stream_window, a.warmup, a.seconds)
                  : UnaryLoad(stubs, rpc, sent, n).Run(a.warmup, a.seconds);
          std::string who = rpc == Rpc::kPredict   ? "predict"
                            : rpc == Rpc::kRefused ? "refusal"
                                                   : "noop";
          of[who + "_qps"].push_back(f.qps);
          of[who + "_p50"].push_back(f.p50_us);
          of[who + "_p99"].push_back(f.p99_us);
          errors += f.errors;
          if (first_error.empty()) first_error = f.first_error;
        }
      }
      if (errors > 0) {
        return Fail(Status(Code::kInternal, std::to_string(errors) + " failed calls in " +
                                                shape.mode + " load at " +
                                                std::to_string(n) +
                                                " in flight, the first: " + first_error));
      }
      std::string mode = shape.mode;
      std::string suffix = "_" + std::to_string(n);
      if (!a.noop) {
        results.Add("predict_" + mode + "_qps" + suffix, Median(of["predict_qps"]),
                    "1/s");
        results.Add("predict_" + mode + "_p50_us" + suffix, Median(of["predict_p50"]),
                    "us");
        continue;
      }
      double noop_qps = Median(of["noop_qps"]);
      double noop_p50 = Median(of["noop_p50"]);
      double noop_p99 = Median(of["noop_p99"]);
      results.Add("noop_" + mode + "_qps" + suffix, noop_qps, "1/s");
      results.Add("noop_" + mode + "_p50_us" + suffix, noop_p50, "us");
      results.Add("noop_" + mode + "_p99_us" + suffix, noop_p99, "us");
      results.Add("predict_" + mode + "_qps" + suffix, Median(of["predict_qps"]), "1/s",
                  noop_qps);
      results.Add("predict_" + mode + "_p50_us" + suffix, Median(of["predict_p50"]), "us",
                  noop_p50);
      results.Add("predict_" + mode + "_p99_us" + suffix, Median(of["predict_p99"]), "us",
                  noop_p99);
      // A refusal (status details built, a metric counted) against an answer.
      const double predict_qps = Median(of["predict_qps"]);
      const double predict_p50 = Median(of["predict_p50"]);
      results.Add("refusal_" + mode + "_qps" + suffix, Median(of["refusal_qps"]), "1/s",
                  predict_qps);
      results.Add("refusal_" + mode + "_p50_us" + suffix, Median(of["refusal_p50"]), "us",
                  predict_p50);
    }
  }
  results.Save();
  return 0;
}

struct IngestArgs {
  std::string target;
  size_t samples = 1'000'000;
  int reps = 3;
  std::string name = "ingest_samples_per_s";
  // An earlier figure of the same --out list to report a ratio against.
  std::string baseline;
};

int RunIngest(const IngestArgs& a, Results& results) {
  ClientOptions options{a.target, std::chrono::minutes(10)};
  Client client(options);
  const std::string camera = "bench-ingest";
  if (!client.GetCamera(camera).ok()) {
    v1::RegisterCameraRequest reg;
    reg.mutable_camera()->set_id(camera);
    if (auto c = client.RegisterCamera(reg); !c.ok()) return Fail(c.status());
  }
  std::vector<Sample> run = SyntheticRun(a.samples, 7);
  std::vector<double> rates;
  for (int r = 0; r < a.reps; ++r) {
    v1::RunHeader header;
    header.set_camera_id(camera);
    header.set_note("ingest benchmark");
    auto t0 = Clock::now();
    auto up = client.UploadRun(header, run);
    double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!up.ok()) return Fail(up.status());
    if (up->accepted() != static_cast<int64_t>(run.size())) {
      return Fail(Status(Code::kInternal, "ingest stored " +
                                              std::to_string(up->accepted()) + " of " +
                                              std::to_string(run.size()) + " samples"));
    }
    rates.push_back(run.size() / s);
    // Leave the store as it was, so that repetitions measure the same thing.
    if (auto d = client.DeleteRun(camera, up->run_id()); !d.ok()) return Fail(d.status());
  }
  if (auto base = a.baseline.empty() ? std::nullopt : results.Value(a.baseline)) {
    results.Add(a.name, Median(rates), "1/s", *base);
  } else {
    results.Add(a.name, Median(rates), "1/s");
  }
  results.Save();
  return 0;
}

struct FleetArgs {
  std::string target;
  std::string csv;
  int cameras = 1000;
  size_t samples = 10'000'000;
};

// Trains one model on the bundled run and imports it into every camera of the fleet,
// then stores `samples` samples in runs of at most 1M.
int RunFleet(const FleetArgs& a) {
  Client client(ClientOptions{a.target, std::chrono::minutes(10)});
  const std::string seed = "bench-fleet-seed";
  if (Status s = EnsureTrainedCamera(client, seed, a.csv); !s.ok()) return Fail(s);
  auto listed = client.ListModels(seed);
  if (!listed.ok()) return Fail(listed.status());
  auto model = client.GetModel(seed, listed->versions(0).version());
  if (!model.ok()) return Fail(model.status());
  for (int i = 0; i < a.cameras; ++i) {
    std::string id = "fleet-" + std::to_string(i);
    if (client.GetCamera(id).ok()) continue;
    v1::RegisterCameraRequest reg;
    reg.mutable_camera()->set_id(id);
    reg.mutable_camera()->set_cell_id("cell-" + std::to_string(i % 50));
    for (double b : {165.0, 200.0}) reg.mutable_camera()->add_boundaries_lux(b);
    if (auto c = client.RegisterCamera(reg); !c.ok()) return Fail(c.status());
    if (auto m = client.ImportModel(id, *model, true); !m.ok()) return Fail(m.status());
  }
  size_t left = a.samples;
  for (int i = 0; left > 0; ++i) {
    size_t n = std::min<size_t>(left, 1'000'000);
    v1::RunHeader header;
    header.set_camera_id("fleet-" + std::to_string(i % a.cameras));
    auto up = client.UploadRun(header, SyntheticRun(n, 100 + i));
    if (!up.ok()) return Fail(up.status());
    left -= n;
  }
  return 0;
}

}  // namespace
}  // namespace luxpose::bench

int main(int argc, char** argv) {
  using namespace luxpose::bench;
  CLI::App app{"luxpose-loadgen: RPC, ingest and fleet figures of a luxpose-server"};
  app.require_subcommand(1);
  std::string out = "loadgen.json";
  app.add_option("--out", out, "JSON list to append results to")->capture_default_str();

  RpcArgs rpc;
  auto* rpc_cmd = app.add_subcommand("rpc", "Predict against the no-op Echo");
  rpc_cmd->add_option("--target", rpc.target, "server address")->required();
  rpc_cmd->add_option("--csv", rpc.csv, "calibration run to train the camera on")
      ->required();
  rpc_cmd->add_option("--inflight", rpc.inflight, "calls in flight, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  rpc_cmd
      ->add_option("--stream-window", rpc.stream_window,
                   "requests one stream keeps unanswered")
      ->capture_default_str();
  rpc_cmd->add_flag("!--no-noop", rpc.noop, "Predict alone, without the Echo baseline");
  rpc_cmd->add_option("--seconds", rpc.seconds, "measured seconds per repetition")
      ->capture_default_str();
  rpc_cmd->add_option("--warmup", rpc.warmup, "unmeasured seconds first")
      ->capture_default_str();
  rpc_cmd->add_option("--reps", rpc.reps, "repetitions (the median is kept)")
      ->capture_default_str();

  IngestArgs ingest;
  auto* ingest_cmd = app.add_subcommand("ingest", "a streamed run into the store");
  ingest_cmd->add_option("--target", ingest.target, "server address")->required();
  ingest_cmd->add_option("--samples", ingest.samples, "samples per run")
      ->capture_default_str();
  ingest_cmd->add_option("--reps", ingest.reps, "repetitions (the median is kept)")
      ->capture_default_str();
  ingest_cmd->add_option("--name", ingest.name, "the figure's name")
      ->capture_default_str();
  ingest_cmd->add_option("--baseline", ingest.baseline,
                         "an earlier figure in --out to give the ratio against");

  FleetLoadArgs load;
  auto* load_cmd = app.add_subcommand(
      "fleet-load", "robots streaming PredictStream at a rate each, through replicas");
  AddFleetLoadOptions(*load_cmd, load);

  FleetArgs fleet;
  auto* fleet_cmd = app.add_subcommand("fleet", "cameras with models, and samples");
  fleet_cmd->add_option("--target", fleet.target, "server address")->required();
  fleet_cmd->add_option("--csv", fleet.csv, "calibration run of the model")->required();
  fleet_cmd->add_option("--cameras", fleet.cameras, "cameras")->capture_default_str();
  fleet_cmd->add_option("--samples", fleet.samples, "samples stored in all")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  Results results(out);
  if (*rpc_cmd) return RunRpc(rpc, results);
  if (*ingest_cmd) return RunIngest(ingest, results);
  if (*load_cmd) return RunFleetLoad(load, results);
  return RunFleet(fleet);
}
