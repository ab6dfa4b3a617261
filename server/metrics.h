// Metrics: the Prometheus series of a luxpose server (prometheus-cpp), fed by an
// interceptor for every RPC and by the Engine as an EngineObserver.
//
// Thread-safe. Series are named luxpose_*, in base units (seconds, meters).
#pragma once

#include <grpcpp/support/server_interceptor.h>
#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "server/domain/engine_observer.h"

namespace luxpose::server {

class Metrics : public EngineObserver {
 public:
  Metrics();

  // Serves /metrics on `listen` (host:port, port 0: any). Throws nothing; returns the
  // port bound, or 0 when it cannot listen.
  int Serve(const std::string& listen);
  // Every /metrics connection holds an exposer (civetweb) thread until its request has
  // arrived or the request timeout has passed, in the order the connections came: a
  // scrape waits about idle connections x timeout / threads (512 idle: 0.4 s; was 16
  // threads and 2 s: 128 idle, 16 s; docs/operations.md). A scraper sends its request
  // with the connection, so 50 ms is ample (on a loaded host scrapes first failed at
  // 2 ms); it bounds a half-sent request too. The kernel queues up to the backlog
  // (capped by net.core.somaxconn) before civetweb accepts; past it a scrape's SYN is
  // dropped and retried a second later.
  static constexpr int kExposerThreads = 64;
  static constexpr int kExposerRequestTimeoutMs = 50;
  static constexpr int kExposerListenBacklog = 4096;

  // Counts and times every RPC: install on the ServerBuilder.
  std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>
  InterceptorFactory();
  void OnRpc(const std::string& method, grpc::StatusCode code, double seconds);

 private:
  // The EngineObserver: called by the domain through its interface only.
  void OnPrediction(const std::string& camera_id, int range) override;
  void OnRejection(const std::string& reason) override;
  void OnFrame(double detect_seconds, bool found) override;
  void OnTraining(double seconds, bool ok) override;
  void OnVersion(const ModelVersion& model) override;
  void OnVersionDeleted(const std::string& camera_id, int64_t version) override;
  void OnQuarantined(const ModelVersion& model) override;
  void OnProduction(const ModelVersion& model) override;
  void OnStoredCounts(int64_t runs, int64_t samples) override;
  void OnCameraDeleted(const std::string& camera_id) override;
  void OnVerification(const Verification& v,
                      const std::vector<double>& nested_mae_mm) override;
  void OnReplicaFeed(bool connected) override;

  std::shared_ptr<prometheus::Registry> registry_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  prometheus::Family<prometheus::Counter>& requests_;
  prometheus::Family<prometheus::Histogram>& latency_;
  prometheus::Family<prometheus::Counter>& predictions_;
  prometheus::Family<prometheus::Counter>& rejections_;
  prometheus::Family<prometheus::Counter>& frames_;
  prometheus::Histogram& detection_seconds_;
  prometheus::Family<prometheus::Counter>& trainings_;
  prometheus::Histogram& training_seconds_;
  prometheus::Family<prometheus::Gauge>& production_version_;
  prometheus::Family<prometheus::Gauge>& holdout_mae_;
  prometheus::Family<prometheus::Gauge>& r2_;
  // 1 for every stored version this server found quarantined (it serves nothing).
  prometheus::Family<prometheus::Gauge>& quarantined_;
  // Held-out coverage of a version's interval: overall ("all"), per depth third
  // ("depth_near", "depth_middle", "depth_far") and per light range ("range_0"...,
  // numbered from 0 as Prediction.range).
  prometheus::Family<prometheus::Gauge>& coverage_;
  // Verifications, by camera and alias: how many (answered or refused), the live
  // |z error| of the answers, whether their interval held the truth, and the nested MAE
  // the alias's version promised (live / promised is the drift alert's ratio).
  prometheus::Family<prometheus::Counter>& verifications_;
  prometheus::Family<prometheus::Histogram>& live_error_;
  prometheus::Family<prometheus::Counter>& live_intervals_;
  prometheus::Family<prometheus::Gauge>& promised_mae_;
  // The aliases seen per camera, to drop their series with the camera.
  std::mutex verified_mu_;
  std::map<std::string, std::set<std::string>> verified_aliases_;
  // 1 while the replica feed listens, 0 while it reconnects; no series on SQLite.
  prometheus::Family<prometheus::Gauge>& replica_feed_;
  prometheus::Family<prometheus::Counter>& replica_feed_losses_;
  prometheus::Gauge& runs_stored_;
  prometheus::Gauge& samples_stored_;
};

}  // namespace luxpose::server
