// luxpose-server: serves per-camera, per-light-range corrections over gRPC.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

#include "server/config.h"
#include "server/grpc/auth.h"
#include "server/grpc/gate.h"
#include "server/grpc/services.h"
#include "server/metrics.h"

#ifndef LUXPOSE_BUILD
#define LUXPOSE_BUILD "luxpose"
#endif

namespace luxpose::server {
namespace {

// A database URL as it may be logged: a password in it is replaced by ***.
std::string Redacted(const std::string& db) {
  size_t scheme = db.find("://");
  size_t at = db.find('@');
  if (scheme == std::string::npos || at == std::string::npos || at < scheme) return db;
  size_t colon = db.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return db;
  return db.substr(0, colon + 1) + "***" + db.substr(at);
}

std::string ReadPem(const std::string& path, const char* what) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  if (!in || text.str().find("-----BEGIN") == std::string::npos) {
    spdlog::critical("cannot read {} '{}' as PEM", what, path);
    return "";
  }
  return text.str();
}

// Plaintext, TLS, or mutual TLS, from the flags; null (logged) when a file is bad.
std::shared_ptr<grpc::ServerCredentials> ServerCredentials(const ServerConfig& config) {
  if (config.tls_cert.empty() && config.tls_key.empty()) {
    if (!config.tls_client_ca.empty()) {
      spdlog::critical("--tls-client-ca needs --tls-cert and --tls-key");
      return nullptr;
    }
    return grpc::InsecureServerCredentials();
  }
  if (config.tls_cert.empty() || config.tls_key.empty()) {
    spdlog::critical("TLS needs both --tls-cert and --tls-key");
    return nullptr;
  }
  grpc::SslServerCredentialsOptions options(
      config.tls_client_ca.empty()
          ? GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE
          : GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
  std::string cert = ReadPem(config.tls_cert, "certificate");
  std::string key = ReadPem(config.tls_key, "private key");
  if (cert.empty() || key.empty()) return nullptr;
  options.pem_key_cert_pairs.push_back({key, cert});
  if (!config.tls_client_ca.empty()) {
    options.pem_root_certs = ReadPem(config.tls_client_ca, "client CA");
    if (options.pem_root_certs.empty()) return nullptr;
  }
  spdlog::info("TLS on{}",
               config.tls_client_ca.empty() ? "" : ", client certificates required");
  return grpc::SslServerCredentials(options);
}

bool IsLoopback(const std::string& listen) {
  for (const char* prefix :
       {"127.", "localhost:", "[::1]:", "ipv4:127.", "ipv6:[::1]:"}) {
    if (listen.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

// Written via a rename, so that a reader never sees a partial file.
void WritePortFile(const std::string& path, int port) {
  if (path.empty()) return;
  std::ofstream(path + ".tmp") << port << "\n";
  std::rename((path + ".tmp").c_str(), path.c_str());
}

int Run(const ServerConfig& config) {
  // Lives until the process ends, on purpose: stopping the metrics HTTP server
  // (civetweb's mg_stop) takes up to 2 s, and it holds nothing to save. Everything that
  // does (the database) is closed before main returns.
  static Metrics& metrics = *new Metrics();
  auto engine = Engine::Open(config.engine, &metrics);
  if (!engine.ok()) {
    spdlog::critical("cannot open {}: {}", Redacted(config.engine.db_path),
                     engine.status().ToString());
    return 1;
  }

  std::shared_ptr<const TokenTable> tokens;
  if (!config.tokens_file.empty()) {
    auto loaded = TokenTable::Load(config.tokens_file);
    if (!loaded.ok()) {
      spdlog::critical("{}", loaded.status().ToString());
      return 1;
    }
    tokens = std::make_shared<const TokenTable>(std::move(loaded).value());
    spdlog::info("{} tokens loaded; every call must carry one", tokens->size());
  } else if (!IsLoopback(config.listen)) {
    if (!config.insecure) {
      spdlog::critical(
          "refusing to serve {} without --tokens: anyone who can reach it could change "
          "models; give --tokens FILE, or --insecure to run open anyway",
          config.listen);
      return 1;
    }
    spdlog::warn("serving {} OPEN to anyone who can reach it (--insecure)",
                 config.listen);
  } else {
    spdlog::warn("no --tokens: serving open, on loopback only");
  }
  Engine& domain = **engine;
  Gate gate(domain.cameras(), tokens);
  CalibrationService calibration(domain.cameras(), domain.predictor(),
                                 domain.extrinsics(), gate);
  ModelService models(domain.training(), domain.versions(), domain.cameras(), gate);
  int window =
      config.frame_window > 0
          ? config.frame_window
          : 2 * static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  PredictionService prediction(domain.predictor(), domain.extrinsics(), gate, window);
  DiagnosticsService diagnostics(gate);
  MonitoringService monitoring(domain.monitor(), gate);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  int metrics_port = 0;
  if (!config.metrics_listen.empty()) {
    metrics_port = metrics.Serve(config.metrics_listen);
    if (metrics_port == 0) return 1;
    spdlog::info("metrics on http://{}/metrics (port {})", config.metrics_listen,
                 metrics_port);
  }

  grpc::ServerBuilder builder;
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>>
      interceptors;
  interceptors.push_back(metrics.InterceptorFactory());
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  int port = 0;
  auto credentials = ServerCredentials(config);
  if (!credentials) return 1;
  builder.AddListeningPort(config.listen, credentials, &port);
  builder.SetMaxReceiveMessageSize(config.max_message_bytes);
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS,
                             config.max_streams_per_connection);
  if (config.max_connection_age_ms > 0) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS,
                               config.max_connection_age_ms);
    // Calls in flight when the age is reached get the shutdown grace to finish.
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS,
                               config.shutdown_grace_ms);
  }
  builder.RegisterService(&calibration);
  builder.RegisterService(&models);
  builder.RegisterService(&prediction);
  builder.RegisterService(&diagnostics);
  builder.RegisterService(&monitoring);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    spdlog::critical("cannot listen on {}", config.listen);
    return 1;
  }
  // Health answers for the server ("") and for each of its services by name.
  for (const char* name :
       {v1::CalibrationService::service_full_name(),
        v1::ModelService::service_full_name(), v1::PredictionService::service_full_name(),
        v1::DiagnosticsService::service_full_name(),
        v1::MonitoringService::service_full_name()}) {
    server->GetHealthCheckService()->SetServingStatus(name, true);
  }
  spdlog::info("{} serving on {} (port {}), database {}", LUXPOSE_BUILD, config.listen,
               port, Redacted(config.engine.db_path));
  WritePortFile(config.metrics_port_file, metrics_port);
  WritePortFile(config.port_file, port);

  // Signals were blocked in main before any thread started; wait for one here.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  int sig = 0;
  sigwait(&signals, &sig);
  spdlog::info("received {}, shutting down (grace {} ms)",
               sig == SIGINT ? "SIGINT" : "SIGTERM", config.shutdown_grace_ms);
  server->GetHealthCheckService()->SetServingStatus(false);
  if (config.drain_ms > 0) {
    // Health says NOT_SERVING while calls are still taken, so that balancers move away
    // before the port closes.
    spdlog::info("draining for {} ms", config.drain_ms);
    std::this_thread::sleep_for(std::chrono::milliseconds(config.drain_ms));
  }
  (*engine)->events().Close();  // ends WatchModels streams, so they do not hold shutdown
  server->Shutdown(std::chrono::system_clock::now() +
                   std::chrono::milliseconds(config.shutdown_grace_ms));
  spdlog::debug("in-flight calls done");
  server->Wait();
  engine->reset();  // closes the database (a clean WAL checkpoint) before saying so
  spdlog::info("stopped");
  return 0;
}

}  // namespace
}  // namespace luxpose::server

int main(int argc, char** argv) {
  luxpose::server::ServerConfig config;
  config.engine.server_build = LUXPOSE_BUILD;
  CLI::App app{
      "luxpose-server: light-aware correction of fiducial-marker poses, over gRPC"};
  app.add_option("--listen", config.listen,
                 "host:port to serve on (port 0: any free port)")
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--db", config.engine.db_path,
                 "SQLite database file, or postgresql://user@host:port/dbname")
      ->capture_default_str();
  app.add_option("--tls-cert", config.tls_cert, "PEM certificate chain: serve TLS");
  app.add_option("--tls-key", config.tls_key, "PEM private key of --tls-cert");
  app.add_option("--tls-client-ca", config.tls_client_ca,
                 "PEM CA: require client certificates it signed (mutual TLS)");
  app.add_option("--tokens", config.tokens_file,
                 "JSON file of token hashes and roles; without it the server is open");
  app.add_flag("--insecure", config.insecure,
               "serve open (no --tokens) on an address other than loopback");
  app.add_option("--metrics-listen", config.metrics_listen,
                 "host:port for Prometheus /metrics (empty: off)")
      ->capture_default_str();
  app.add_option("--metrics-port-file", config.metrics_port_file,
                 "write the bound metrics port to this file");
  app.add_option("--port-file", config.port_file, "write the bound port to this file");
  app.add_option("--log-level", config.log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  app.add_option("--max-message-bytes", config.max_message_bytes, "largest gRPC message")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-streams-per-connection", config.max_streams_per_connection,
                 "concurrent calls one client connection may have open")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-samples-per-run", config.engine.max_samples_per_run,
                 "largest calibration run accepted")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-frame-bytes", config.engine.frame_limits.max_frame_bytes,
                 "largest frame accepted, encoded or raw")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--frame-window", config.frame_window,
                 "frames of one video stream worked on at once (0: twice the cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-connection-age-ms", config.max_connection_age_ms,
                 "close client connections this old, so clients re-resolve (0: never)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--drain-ms", config.drain_ms,
                 "on SIGTERM, report NOT_SERVING this long before refusing calls")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--shutdown-grace-ms", config.shutdown_grace_ms,
                 "how long in-flight calls may finish on SIGTERM")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  spdlog::set_default_logger(spdlog::stderr_color_mt("luxpose"));
  spdlog::set_level(spdlog::level::from_str(config.log_level));
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return luxpose::server::Run(config);
}
