#include "server/metrics.h"

#include <google/protobuf/descriptor.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>

namespace luxpose::server {
namespace {

using prometheus::Histogram;

// 50 us to 1 s.
Histogram::BucketBoundaries LatencyBuckets() {
  return {0.00005, 0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005,
          0.01,    0.025,  0.05,    0.1,    0.25,  0.5,    1.0};
}

// |z error| in meters: 0.5 mm to 0.25 m.
Histogram::BucketBoundaries ErrorBuckets() {
  return {0.0005, 0.001, 0.002, 0.003, 0.005, 0.0075,
          0.01,   0.015, 0.025, 0.05,  0.1,   0.25};
}

Histogram::BucketBoundaries SlowBuckets() {
  return {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30};
}

const char* CodeName(grpc::StatusCode code) {
  static const char* kNames[] = {"OK",
                                 "CANCELLED",
                                 "UNKNOWN",
                                 "INVALID_ARGUMENT",
                                 "DEADLINE_EXCEEDED",
                                 "NOT_FOUND",
                                 "ALREADY_EXISTS",
                                 "PERMISSION_DENIED",
                                 "RESOURCE_EXHAUSTED",
                                 "FAILED_PRECONDITION",
                                 "ABORTED",
                                 "OUT_OF_RANGE",
                                 "UNIMPLEMENTED",
                                 "INTERNAL",
                                 "UNAVAILABLE",
                                 "DATA_LOSS",
                                 "UNAUTHENTICATED"};
  int i = static_cast<int>(code);
  return i >= 0 && i <= 16 ? kNames[i] : "UNKNOWN";
}

// The method label of a call: "Service/Method" for a method this server has, "unknown"
// for anything else, so that what clients send cannot mint new series.
std::string MethodLabel(const char* path) {
  std::string method = path && path[0] == '/' ? path + 1 : path ? path : "";
  const size_t slash = method.find('/');
  if (slash == std::string::npos) return "unknown";
  const std::string service = method.substr(0, slash);
  const std::string name = method.substr(slash + 1);
  if (service == "grpc.health.v1.Health") {
    return name == "Check" || name == "Watch" ? method : "unknown";
  }
  const auto* descriptor =
      google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(service);
  return descriptor && descriptor->FindMethodByName(name) ? method : "unknown";
}

class RpcInterceptor : public grpc::experimental::Interceptor {
 public:
  RpcInterceptor(grpc::experimental::ServerRpcInfo* info, Metrics* metrics)
      : method_(MethodLabel(info->method())),
        metrics_(metrics),
        start_(std::chrono::steady_clock::now()) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    using grpc::experimental::InterceptionHookPoints;
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      grpc::Status status = methods->GetSendStatus();
      metrics_->OnRpc(
          method_, status.error_code(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start_)
              .count());
    }
    methods->Proceed();
  }

 private:
  std::string method_;
  Metrics* metrics_;
  std::chrono::steady_clock::time_point start_;
};

class RpcInterceptorFactory
    : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit RpcInterceptorFactory(Metrics* metrics) : metrics_(metrics) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new RpcInterceptor(info, metrics_);
  }

 private:
  Metrics* metrics_;
};

}  // namespace

Metrics::Metrics()
    : registry_(std::make_shared<prometheus::Registry>()),
      requests_(prometheus::BuildCounter()
                    .Name("luxpose_rpc_requests_total")
                    .Help("RPCs finished, by method and status code")
                    .Register(*registry_)),
      latency_(prometheus::BuildHistogram()
                   .Name("luxpose_rpc_duration_seconds")
                   .Help("RPC time in the server, by method")
                   .Register(*registry_)),
      predictions_(
          prometheus::BuildCounter()
              .Name("luxpose_predictions_total")
              .Help("Corrected positions served, by camera and light range (0-based)")
              .Register(*registry_)),
      rejections_(prometheus::BuildCounter()
                      .Name("luxpose_prediction_rejections_total")
                      .Help("Predictions refused, by reason")
                      .Register(*registry_)),
      frames_(
          prometheus::BuildCounter()
              .Name("luxpose_frames_processed_total")
              .Help(
                  "Frames detected for prediction, by whether a tracked marker was found")
              .Register(*registry_)),
      detection_seconds_(prometheus::BuildHistogram()
                             .Name("luxpose_detection_duration_seconds")
                             .Help("Decoding plus marker detection and pose, per frame")
                             .Register(*registry_)
                             .Add({}, LatencyBuckets())),
      trainings_(prometheus::BuildCounter()
                     .Name("luxpose_trainings_total")
                     .Help("Trainings, by result")
                     .Register(*registry_)),
      training_seconds_(prometheus::BuildHistogram()
                            .Name("luxpose_training_duration_seconds")
                            .Help("Time to load samples, fit, cross-validate and store")
                            .Register(*registry_)
                            .Add({}, SlowBuckets())),
      production_version_(
          prometheus::BuildGauge()
              .Name("luxpose_production_version")
              .Help("The model version a camera's production alias points at")
              .Register(*registry_)),
      holdout_mae_(
          prometheus::BuildGauge()
              .Name("luxpose_model_holdout_mae_meters")
              .Help("Held-out mean |z error| of a version, per model (ranged, simple)")
              .Register(*registry_)),
      r2_(prometheus::BuildGauge()
              .Name("luxpose_model_r2")
              .Help("In-sample R^2 of a version's per-range correction")
              .Register(*registry_)),
      quarantined_(prometheus::BuildGauge()
                       .Name("luxpose_version_quarantined")
                       .Help("1 for a stored version that failed its checks when read "
                             "and serves nothing")
                       .Register(*registry_)),
      coverage_(prometheus::BuildGauge()
                    .Name("luxpose_interval_holdout_coverage_ratio")
                    .Help("Held-out coverage of a version's prediction interval, overall "
                          "and per depth third and light range (group)")
                    .Register(*registry_)),
      verifications_(prometheus::BuildCounter()
                         .Name("luxpose_verifications_total")
                         .Help("Verifications judged, by camera, alias and outcome "
                               "(answered, refused)")
                         .Register(*registry_)),
      live_error_(prometheus::BuildHistogram()
                      .Name("luxpose_verification_abs_error_meters")
                      .Help("Live |corrected - true z| of verified answers, by camera "
                            "and alias")
                      .Register(*registry_)),
      live_intervals_(prometheus::BuildCounter()
                          .Name("luxpose_verification_intervals_total")
                          .Help("Verified answers with an interval, by camera, alias and "
                                "whether it held the true z (held: true, false)")
                          .Register(*registry_)),
      promised_mae_(prometheus::BuildGauge()
                        .Name("luxpose_verification_promised_mae_meters")
                        .Help("The nested held-out MAE of the version an alias answered "
                              "its latest verification with")
                        .Register(*registry_)),
      replica_feed_(prometheus::BuildGauge()
                        .Name("luxpose_replica_feed_connected")
                        .Help("On PostgreSQL: 1 while this server follows the model "
                              "changes of other servers, 0 while its feed reconnects")
                        .Register(*registry_)),
      replica_feed_losses_(prometheus::BuildCounter()
                               .Name("luxpose_replica_feed_losses_total")
                               .Help("On PostgreSQL: times this server's feed of other "
                                     "servers' model changes was lost or could not open")
                               .Register(*registry_)),
      runs_stored_(prometheus::BuildGauge()
                       .Name("luxpose_runs_stored")
                       .Help("Calibration runs in the database")
                       .Register(*registry_)
                       .Add({})),
      samples_stored_(prometheus::BuildGauge()
                          .Name("luxpose_samples_stored")
                          .Help("Calibration samples in the database")
                          .Register(*registry_)
                          .Add({})) {}

int Metrics::Serve(const std::string& listen) {
  try {
    // Idle connections (silent, or a request half sent) each hold a thread until the
    // request timeout and queue ahead of a scrape: threads and timeout bound the wait,
    // the backlog keeps the scrape's SYN from being dropped (see metrics.h).
    exposer_ = std::make_unique<prometheus::Exposer>(std::vector<std::string>{
        "listening_ports", listen, "num_threads", std::to_string(kExposerThreads),
        "request_timeout_ms", std::to_string(kExposerRequestTimeoutMs), "listen_backlog",
        std::to_string(kExposerListenBacklog)});
  } catch (const std::exception& e) {
    spdlog::critical(
        "cannot serve metrics on {}: {}. Is another luxpose-server on this host? Give "
        "each its own --metrics-listen HOST:PORT, or --metrics-listen \"\" for none",
        listen, e.what());
    return 0;
  }
  exposer_->RegisterCollectable(registry_);
  auto ports = exposer_->GetListeningPorts();
  return ports.empty() ? 0 : ports.front();
}

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>
Metrics::InterceptorFactory() {
  return std::make_unique<RpcInterceptorFactory>(this);
}

void Metrics::OnRpc(const std::string& method, grpc::StatusCode code, double seconds) {
  requests_.Add({{"method", method}, {"code", CodeName(code)}}).Increment();
  latency_.Add({{"method", method}}, LatencyBuckets()).Observe(seconds);
}

void Metrics::OnPrediction(const std::string& camera_id, int range) {
  predictions_.Add({{"camera", camera_id}, {"range", std::to_string(range)}}).Increment();
}

void Metrics::OnRejection(const std::string& reason) {
  rejections_.Add({{"reason", reason}}).Increment();
}

void Metrics::OnFrame(double detect_seconds, bool found) {
  frames_.Add({{"result", found ? "found" : "no_marker"}}).Increment();
  detection_seconds_.Observe(detect_seconds);
}

void Metrics::OnTraining(double seconds, bool ok) {
  trainings_.Add({{"result", ok ? "ok" : "failed"}}).Increment();
  if (ok) training_seconds_.Observe(seconds);
}

void Metrics::OnVersion(const ModelVersion& m) {
  if (!m.quarantined.empty()) return;  // its figures are gone: OnQuarantined says so
  std::string version = std::to_string(m.version);
  holdout_mae_.Add({{"camera", m.camera_id}, {"version", version}, {"model", "ranged"}})
      .Set(m.holdout.ranged.mae_mm / 1000);
  holdout_mae_.Add({{"camera", m.camera_id}, {"version", version}, {"model", "simple"}})
      .Set(m.holdout.simple.mae_mm / 1000);
  r2_.Add({{"camera", m.camera_id}, {"version", version}}).Set(m.ranged.r2);
  if (m.interval.count == 0) return;
  auto set = [&](const std::string& group, double coverage) {
    coverage_.Add({{"camera", m.camera_id}, {"version", version}, {"group", group}})
        .Set(coverage);
  };
  set("all", m.interval.coverage);
  const char* thirds[] = {"depth_near", "depth_middle", "depth_far"};
  for (size_t k = 0; k < m.interval.by_depth.size() && k < 3; ++k) {
    if (m.interval.by_depth[k].count > 0) set(thirds[k], m.interval.by_depth[k].coverage);
  }
  for (size_t r = 0; r < m.interval.by_range.size(); ++r) {
    const CoverageGroup& g = m.interval.by_range[r];
    if (g.count > 0) set("range_" + std::to_string(r), g.coverage);
  }
}

void Metrics::OnVersionDeleted(const std::string& camera_id, int64_t version) {
  std::string v = std::to_string(version);
  for (const char* model : {"ranged", "simple"}) {
    holdout_mae_.Remove(
        &holdout_mae_.Add({{"camera", camera_id}, {"version", v}, {"model", model}}));
  }
  r2_.Remove(&r2_.Add({{"camera", camera_id}, {"version", v}}));
  quarantined_.Remove(&quarantined_.Add({{"camera", camera_id}, {"version", v}}));
  std::vector<std::string> groups = {"all", "depth_near", "depth_middle", "depth_far"};
  for (size_t r = 0; r < IntervalCalibration::kMaxGroups; ++r)
    groups.push_back("range_" + std::to_string(r));
  for (const std::string& group : groups) {
    coverage_.Remove(
        &coverage_.Add({{"camera", camera_id}, {"version", v}, {"group", group}}));
  }
}

void Metrics::OnQuarantined(const ModelVersion& m) {
  quarantined_.Add({{"camera", m.camera_id}, {"version", std::to_string(m.version)}})
      .Set(1);
}

void Metrics::OnProduction(const ModelVersion& m) {
  production_version_.Add({{"camera", m.camera_id}}).Set(static_cast<double>(m.version));
}

void Metrics::OnStoredCounts(int64_t runs, int64_t samples) {
  runs_stored_.Set(static_cast<double>(runs));
  samples_stored_.Set(static_cast<double>(samples));
}

void Metrics::OnVerification(const Verification& v,
                             const std::vector<double>& nested_mae_mm) {
  {
    std::lock_guard lock(verified_mu_);
    for (const VerifiedAnswer& a : v.answers)
      verified_aliases_[v.camera_id].insert(a.alias);
  }
  for (size_t i = 0; i < v.answers.size(); ++i) {
    const VerifiedAnswer& a = v.answers[i];
    const prometheus::Labels labels{{"camera", v.camera_id}, {"alias", a.alias}};
    auto with = [&](const char* key, const char* value) {
      prometheus::Labels l = labels;
      l[key] = value;
      return l;
    };
    verifications_.Add(with("outcome", a.answered ? "answered" : "refused")).Increment();
    if (i < nested_mae_mm.size()) promised_mae_.Add(labels).Set(nested_mae_mm[i] / 1000);
    if (!a.answered) continue;
    live_error_.Add(labels, ErrorBuckets())
        .Observe(std::abs(a.z_mm - v.true_z_mm) / 1000);
    if (a.has_interval) {
      const bool held = a.z_lo_mm <= v.true_z_mm && v.true_z_mm <= a.z_hi_mm;
      live_intervals_.Add(with("held", held ? "true" : "false")).Increment();
    }
  }
}

void Metrics::OnReplicaFeed(bool connected) {
  replica_feed_.Add({}).Set(connected ? 1 : 0);
  if (!connected) replica_feed_losses_.Add({}).Increment();
}

void Metrics::OnCameraDeleted(const std::string& camera_id) {
  production_version_.Remove(&production_version_.Add({{"camera", camera_id}}));
  std::set<std::string> aliases;
  {
    std::lock_guard lock(verified_mu_);
    aliases = std::move(verified_aliases_[camera_id]);
    verified_aliases_.erase(camera_id);
  }
  for (const std::string& alias : aliases) {
    const prometheus::Labels labels{{"camera", camera_id}, {"alias", alias}};
    for (const char* outcome : {"answered", "refused"}) {
      prometheus::Labels l = labels;
      l["outcome"] = outcome;
      verifications_.Remove(&verifications_.Add(l));
    }
    for (const char* held : {"true", "false"}) {
      prometheus::Labels l = labels;
      l["held"] = held;
      live_intervals_.Remove(&live_intervals_.Add(l));
    }
    live_error_.Remove(&live_error_.Add(labels, ErrorBuckets()));
    promised_mae_.Remove(&promised_mae_.Add(labels));
  }
}

}  // namespace luxpose::server
