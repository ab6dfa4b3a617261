#include "tests/test_support.h"

#include <arpa/inet.h>
#include <grpc/grpc.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

namespace luxpose::testing {

namespace fs = std::filesystem;

void ExpectStatus(const Status& s, Code code, const std::string& fragment) {
  EXPECT_EQ(s.code(), code) << s.ToString();
  EXPECT_NE(s.message().find(fragment), std::string::npos)
      << "'" << fragment << "' not in: " << s.message();
}

GrpcInitialized::GrpcInitialized() { grpc_init(); }

GrpcInitialized::~GrpcInitialized() { grpc_shutdown(); }

ServerProcess::ServerProcess(const std::string& db_path,
                             std::vector<std::string> extra_args) {
  std::string port_file = (dir_.path() / "port").string();
  std::string metrics_port_file = (dir_.path() / "metrics-port").string();
  // LUXPOSE_TEST_SERVER_LOG keeps the server's log at that path, for debugging.
  const char* keep = std::getenv("LUXPOSE_TEST_SERVER_LOG");
  std::string log_file = keep ? keep : (dir_.path() / "server.log").string();
  log_file_ = log_file;
  std::vector<std::string> args = {LUXPOSE_SERVER_BIN,
                                   "--listen",
                                   "127.0.0.1:0",
                                   "--db",
                                   db_path,
                                   "--port-file",
                                   port_file,
                                   "--metrics-listen",
                                   "127.0.0.1:0",
                                   "--metrics-port-file",
                                   metrics_port_file,
                                   "--log-level",
                                   keep ? "debug" : "warn"};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  pid_ = ::fork();
  if (pid_ == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive a test that crashed
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    FILE* log = std::fopen(log_file.c_str(), "w");
    if (log) ::dup2(fileno(log), STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(port_file);
    int port = 0;
    if (in >> port && port > 0) {
      address_ = "127.0.0.1:" + std::to_string(port);
      std::ifstream metrics(metrics_port_file);
      metrics >> metrics_port_;
      return;
    }
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      std::ifstream log(log_file);
      std::stringstream text;
      text << log.rdbuf();
      ADD_FAILURE() << "luxpose-server exited at start: " << text.str();
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ADD_FAILURE() << "luxpose-server did not start listening within 20 s";
}

std::string ServerProcess::Log() const {
  std::ifstream in(log_file_);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

void ServerProcess::Terminate() {
  if (pid_ > 0) ::kill(pid_, SIGTERM);
}

int ServerProcess::Wait() {
  if (pid_ <= 0) return -1;
  int status = 0;
  for (int i = 0; i < 1000; ++i) {
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  Kill();
  return -1;
}

int ServerProcess::Stop() {
  Terminate();
  return Wait();
}

void ServerProcess::Kill() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
}

ServerProcess::~ServerProcess() { Stop(); }

namespace {

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

CommandResult RunCtl(const std::string& server, const std::vector<std::string>& args) {
  TempDir dir;
  std::string cmd = Quote(LUXPOSECTL_BIN) + " --server " + Quote(server);
  for (const auto& a : args) cmd += " " + Quote(a);
  cmd += " >" + Quote((dir.path() / "out").string()) + " 2>" +
         Quote((dir.path() / "err").string());
  int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(dir.path() / "out");
  r.err = Slurp(dir.path() / "err");
  return r;
}

CommandResult RunCtlOnTerminal(const std::string& server,
                               const std::vector<std::string>& args) {
  TempDir dir;
  std::string ctl = Quote(LUXPOSECTL_BIN) + " --server " + Quote(server);
  for (const auto& a : args) ctl += " " + Quote(a);
  // script(1) runs the command on a pseudo-terminal and copies all it shows to stdout.
  std::string cmd = "script -qec " + Quote(ctl) + " /dev/null >" +
                    Quote((dir.path() / "out").string()) + " 2>/dev/null";
  int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(dir.path() / "out");
  return r;
}

std::string HttpGet(int port, const std::string& path) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string response;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
    std::string request = "GET " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    if (::send(fd, request.data(), request.size(), 0) ==
        static_cast<ssize_t>(request.size())) {
      char buf[65536];
      ssize_t n;
      while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) response.append(buf, n);
    }
  }
  ::close(fd);
  size_t body = response.find("\r\n\r\n");
  return body == std::string::npos ? "" : response.substr(body + 4);
}

std::string DataPath(const std::string& name) {
  return std::string(LUXPOSE_DATA_DIR) + "/" + name;
}

v1::RegisterCameraRequest RigCamera(const std::string& id) {
  v1::RegisterCameraRequest reg;
  v1::Camera* c = reg.mutable_camera();
  c->set_id(id);
  v1::Intrinsics* k = c->mutable_intrinsics();
  k->set_fx(1000), k->set_fy(1000), k->set_cx(640), k->set_cy(360);
  k->set_width(1280), k->set_height(720);
  c->mutable_marker()->set_dictionary("DICT_6X6_250");
  c->mutable_marker()->set_side_mm(40);
  return reg;
}

std::vector<Sample> ActeckRun() { return BundledRun(); }

}  // namespace luxpose::testing
