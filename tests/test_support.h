// Test support: a real luxpose-server process on a free loopback port with its own
// temporary directory, and a way to run luxposectl.
//
// The server is stopped (SIGTERM, then SIGKILL after a grace period) when the object
// goes, so no test leaves a process behind.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "formats/run_csv.h"
#include "luxpose/v1/camera.pb.h"
#include "testing/bundled_run.h"
#include "testing/temp_dir.h"

namespace luxpose::testing {

// Keeps gRPC initialized while it lives. A test whose clients live on worker threads
// holds one, so that gRPC never shuts down on such a thread when its last client goes:
// in gRPC 1.51 that shutdown can wait forever after the server was killed.
class GrpcInitialized {
 public:
  GrpcInitialized();
  ~GrpcInitialized();
  GrpcInitialized(const GrpcInitialized&) = delete;
  GrpcInitialized& operator=(const GrpcInitialized&) = delete;
};

class ServerProcess {
 public:
  // Starts luxpose-server on `db_path` with `extra_args`, and waits until it listens.
  ServerProcess(const std::string& db_path, std::vector<std::string> extra_args = {});
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  const std::string& address() const { return address_; }
  int metrics_port() const { return metrics_port_; }
  int pid() const { return pid_; }
  // What the server has logged so far.
  std::string Log() const;
  // Sends SIGTERM and returns the exit status (-1 if it had to be killed).
  int Stop();
  // Sends SIGTERM and returns at once; Wait() then collects the exit status.
  void Terminate();
  // The exit status, waiting up to 20 s (then SIGKILL, and -1).
  int Wait();
  // SIGKILL, and waits for the process to be gone.
  void Kill();

 private:
  int pid_ = -1;
  std::string address_;
  int metrics_port_ = 0;
  std::string log_file_;
  TempDir dir_;
};

// Expects `s` to carry `code` and a message that contains `fragment`.
void ExpectStatus(const Status& s, Code code, const std::string& fragment);

struct CommandResult {
  int exit_code = 0;
  std::string out;
  std::string err;
};

// Runs luxposectl with `args` against `server`.
CommandResult RunCtl(const std::string& server, const std::vector<std::string>& args);
// The same on a pseudo-terminal (script(1)): `out` is all the terminal showed, stdout and
// stderr together.
CommandResult RunCtlOnTerminal(const std::string& server,
                               const std::vector<std::string>& args);

// The body of GET http://127.0.0.1:port/path ("" when it fails).
std::string HttpGet(int port, const std::string& path);

std::string DataPath(const std::string& name);
std::vector<Sample> ActeckRun();

// A camera that sends frames as the rig renders them: 1280x720, fx = fy = 1000, a 40 mm
// DICT_6X6_250 marker.
v1::RegisterCameraRequest RigCamera(const std::string& id);

}  // namespace luxpose::testing
