#include "client/cli/common.h"

#include <cstdlib>
#include <iostream>

#include "client/csv.h"

namespace luxpose::cli {

int Fail(const Status& s) {
  std::cerr << "error: " << s.ToString() << "\n";
  return 1;
}

void PrintJson(const nlohmann::json& j) { std::cout << j.dump(2) << "\n"; }

ClientOptions ClientOptionsOf(const Globals& g) {
  ClientOptions c(g.server, std::chrono::milliseconds(g.timeout_ms), g.token);
  auto pem = [](const std::string& path) -> std::string {
    if (path.empty()) return "";
    auto text = ReadFile(path);
    if (!text.ok()) std::exit(Fail(text.status()));
    return *text;
  };
  c.tls_ca = pem(g.tls_ca);
  c.tls_cert = pem(g.tls_cert);
  c.tls_key = pem(g.tls_key);
  c.tls_server_name = g.tls_server_name;
  return c;
}

void OnParsed(CLI::App* cmd, Globals& g, Action run) {
  cmd->add_flag("--json", g.json, "print exactly one JSON document");
  cmd->callback([&g, run = std::move(run)] { g.action = run; });
}

}  // namespace luxpose::cli
