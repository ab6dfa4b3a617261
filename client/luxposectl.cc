// luxposectl: the command-line client of luxpose, on top of luxpose::Client.
//
// Every command takes --json and then prints exactly one JSON document on stdout. Any
// error exits non-zero with the server's status code, message and reason on stderr
// (with --json, also {"error": {...}} on stdout). The commands
// are in client/cli/, one file per group.
#include <CLI/CLI.hpp>
#include <cstdlib>

#include "client/cli/commands.h"
#include "client/cli/common.h"

namespace luxpose::cli {
namespace {

void AddGlobalOptions(CLI::App& app, Globals& g) {
  app.add_option("--server", g.server, "server address (env LUXPOSE_SERVER)")
      ->capture_default_str();
  app.add_flag("--json", g.json, "print exactly one JSON document");
  app.add_option("--token", g.token, "bearer token (env LUXPOSE_TOKEN)");
  app.add_option("--tls-ca", g.tls_ca,
                 "PEM CA of the server's certificate: connect with TLS");
  app.add_option("--tls-cert", g.tls_cert, "PEM client certificate (mutual TLS)");
  app.add_option("--tls-key", g.tls_key, "PEM private key of --tls-cert");
  app.add_option("--tls-server-name", g.tls_server_name,
                 "name to check the server certificate against (default: the host)");
  app.add_option("--timeout-ms", g.timeout_ms, "deadline of each call")
      ->capture_default_str();
}

}  // namespace
}  // namespace luxpose::cli

int main(int argc, char** argv) {
  using namespace luxpose::cli;
  Globals g;
  if (const char* env = std::getenv("LUXPOSE_SERVER")) g.server = env;
  if (const char* env = std::getenv("LUXPOSE_TOKEN")) g.token = env;

  CLI::App app{"luxposectl: operate a luxpose server"};
  app.require_subcommand(1);
  app.fallthrough();  // global options may follow the subcommand
  AddGlobalOptions(app, g);
  AddCameraCommands(app, g);
  AddCaptureCommand(app, g);
  AddRunCommands(app, g);
  AddTrainCommands(app, g);
  AddModelCommands(app, g);
  AddPredictCommands(app, g);
  AddEvaluateCommand(app, g);
  AddVerifyCommands(app, g);
  AddPlanCommand(app, g);
  AddPrintCommands(app, g);
  AddCalibrateCommand(app, g);
  AddHealthCommand(app, g);

  CLI11_PARSE(app, argc, argv);
  ReportErrorsAsJson(g.json);
  ReportServerAddress(g.server);
  luxpose::Client client(ClientOptionsOf(g));
  return g.action(client);
}
