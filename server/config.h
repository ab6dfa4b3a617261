// The server's configuration: one struct, its defaults written here once, filled from
// the command line by main.
#pragma once

#include <string>

#include "server/domain/engine.h"

namespace luxpose::server {

struct ServerConfig {
  // host:port to serve gRPC on; port 0 picks a free one (see port_file).
  std::string listen = "127.0.0.1:50051";
  // When set, the bound port is written to this file once the server accepts calls.
  std::string port_file;
  std::string log_level = "info";
  // Token hashes and roles (see server/grpc/auth.h); empty: open, allowed on loopback
  // only.
  std::string tokens_file;
  // Allow an open server on an address other than loopback.
  bool insecure = false;
  // PEM files. With cert and key the server speaks TLS only; with a client CA as well,
  // clients must present a certificate that CA signed (mutual TLS).
  std::string tls_cert;
  std::string tls_key;
  std::string tls_client_ca;
  // host:port of the Prometheus /metrics endpoint; empty turns it off.
  std::string metrics_listen = "127.0.0.1:9464";
  std::string metrics_port_file;
  // Largest gRPC message accepted, in bytes.
  int max_message_bytes = 64 << 20;
  // Concurrent calls (streams) one client connection may have open.
  int max_streams_per_connection = 100;
  // A client connection is closed (gracefully) after this long, so that long-lived
  // clients re-resolve and spread over replicas started since; 0: never.
  int max_connection_age_ms = 0;
  // In-flight RPCs get this long to finish on SIGINT/SIGTERM.
  int shutdown_grace_ms = 10'000;
  // On SIGTERM, health reports NOT_SERVING this long while calls are still served.
  int drain_ms = 0;
  // Frames of one PredictFrameStream worked on at once (0: twice the cores).
  int frame_window = 0;
  EngineOptions engine;
};

}  // namespace luxpose::server
