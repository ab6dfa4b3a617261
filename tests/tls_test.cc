// TLS and mutual TLS on a real server, with throwaway certificates made by openssl at
// test time.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "client/client.h"
#include "formats/csv.h"
#include "tests/test_support.h"

namespace luxpose {
namespace {

namespace fs = std::filesystem;

// A CA, a server certificate for 127.0.0.1 signed by it, a client certificate signed by
// it, and a second CA that signed nothing of ours.
class Certs {
 public:
  explicit Certs(const fs::path& dir) : dir_(dir) {
    Run("openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=luxpose-test-ca "
        "-keyout ca.key -out ca.pem");
    Run("openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=other-ca "
        "-keyout other.key -out other.pem");
    std::ofstream(dir_ / "san.ext") << "subjectAltName=IP:127.0.0.1,DNS:localhost\n";
    Run("openssl req -newkey rsa:2048 -nodes -subj /CN=127.0.0.1 -keyout server.key "
        "-out server.csr");
    Run("openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial -days "
        "1 "
        "-extfile san.ext -out server.pem");
    Run("openssl req -newkey rsa:2048 -nodes -subj /CN=robot-1 -keyout client.key "
        "-out client.csr");
    Run("openssl x509 -req -in client.csr -CA ca.pem -CAkey ca.key -CAcreateserial -days "
        "1 "
        "-out client.pem");
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Pem(const std::string& name) const { return *ReadFile(Path(name)); }

 private:
  void Run(const std::string& cmd) {
    std::string full = "cd '" + dir_.string() + "' && " + cmd + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(full.c_str()), 0) << cmd;
  }
  fs::path dir_;
};

ClientOptions Tls(const std::string& address, const std::string& ca,
                  const std::string& cert = "", const std::string& key = "") {
  ClientOptions o(address, std::chrono::milliseconds(3000));
  o.tls_ca = ca;
  o.tls_cert = cert;
  o.tls_key = key;
  return o;
}

TEST(Tls, ServesTlsAndRefusesPlaintextAndStrangers) {
  testing::TempDir dir;
  Certs certs(dir.path());
  testing::ServerProcess server(
      (dir.path() / "luxpose.db").string(),
      {"--tls-cert", certs.Path("server.pem"), "--tls-key", certs.Path("server.key")});
  ASSERT_FALSE(server.address().empty());

  Client tls(Tls(server.address(), certs.Pem("ca.pem")));
  auto ok = tls.ListCameras();
  EXPECT_TRUE(ok.ok()) << ok.status().ToString();
  auto health = tls.Health();
  EXPECT_TRUE(health.ok() && *health == "SERVING") << health.status().ToString();

  Client plain(ClientOptions(server.address(), std::chrono::milliseconds(3000)));
  EXPECT_EQ(plain.ListCameras().status().code(), Code::kUnavailable);

  Client wrong_ca(Tls(server.address(), certs.Pem("other.pem")));
  EXPECT_EQ(wrong_ca.ListCameras().status().code(), Code::kUnavailable);

  auto cli = testing::RunCtl(server.address(),
                             {"--tls-ca", certs.Path("ca.pem"), "--tls-server-name",
                              "localhost", "camera", "list", "--json"});
  EXPECT_EQ(cli.exit_code, 0) << cli.err;
}

TEST(Tls, MutualTlsRequiresAClientCertificateFromTheCa) {
  testing::TempDir dir;
  Certs certs(dir.path());
  testing::ServerProcess server(
      (dir.path() / "luxpose.db").string(),
      {"--tls-cert", certs.Path("server.pem"), "--tls-key", certs.Path("server.key"),
       "--tls-client-ca", certs.Path("ca.pem")});
  ASSERT_FALSE(server.address().empty());

  Client with_cert(Tls(server.address(), certs.Pem("ca.pem"), certs.Pem("client.pem"),
                       certs.Pem("client.key")));
  auto ok = with_cert.ListCameras();
  EXPECT_TRUE(ok.ok()) << ok.status().ToString();

  Client without(Tls(server.address(), certs.Pem("ca.pem")));
  EXPECT_EQ(without.ListCameras().status().code(), Code::kUnavailable);

  // A certificate the client CA did not sign is refused too.
  Client self_signed(Tls(server.address(), certs.Pem("ca.pem"), certs.Pem("other.pem"),
                         certs.Pem("other.key")));
  EXPECT_EQ(self_signed.ListCameras().status().code(), Code::kUnavailable);

  auto cli = testing::RunCtl(
      server.address(),
      {"--tls-ca", certs.Path("ca.pem"), "--tls-server-name", "localhost", "--tls-cert",
       certs.Path("client.pem"), "--tls-key", certs.Path("client.key"), "health"});
  EXPECT_EQ(cli.exit_code, 0) << cli.err;
}

TEST(Tls, BadTlsFilesStopTheServerAtStart) {
  testing::TempDir dir;
  std::string cmd =
      std::string(LUXPOSE_SERVER_BIN) + " --listen 127.0.0.1:0 --db '" +
      (dir.path() / "x.db").string() +
      "' --metrics-listen '' --tls-cert /nonexistent.pem --tls-key /nonexistent.key"
      " > /dev/null 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
}

}  // namespace
}  // namespace luxpose
