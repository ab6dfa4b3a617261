// health: the gRPC health check of the server.
#include "client/cli/commands.h"
#include "client/text_output.h"

namespace luxpose::cli {
namespace {

int Health(const Globals& g, Client& client) {
  auto r = client.Health();
  if (!r.ok()) return Fail(r.status());
  Emit(g, nlohmann::json{{"status", *r}}, [&] { Print("{}\n", *r); });
  return g.json || *r == "SERVING" ? 0 : 1;
}

}  // namespace

void AddHealthCommand(CLI::App& app, Globals& g) {
  auto* health = app.add_subcommand("health", "gRPC health check of the server");
  OnParsed(health, g, [&g](Client& c) { return Health(g, c); });
}

}  // namespace luxpose::cli
