// models: a camera's model versions and their aliases (list, show, diff, delete,
// activate, rollback, export, import; `models ID` lists).
#include <fstream>
#include <memory>
#include <vector>

#include "client/answer_json.h"
#include "client/cli/commands.h"
#include "client/text_output.h"
#include "formats/csv.h"

namespace luxpose::cli {
namespace {

using nlohmann::json;

// One struct for `models` and all its subcommands: `models ID --version N list` reads
// the options given before the subcommand too.
struct ModelOptions {
  std::string camera_id;
  int64_t version = 0;
  int64_t other_version = 0;
  std::string alias;
  std::string from_alias;
  std::string baseline_alias;
  std::string since;
  std::string out_file;
  std::string file;
  bool activate = false;
};

int ShowModel(const Result<v1::ModelVersion>& r, const Globals& g) {
  return Emit(g, r, PrintModel);
}

// The versions of the camera, or with --version one in full.
int List(const ModelOptions& o, const Globals& g, Client& client) {
  if (o.version > 0) return ShowModel(client.GetModel(o.camera_id, o.version), g);
  auto r = client.ListModels(o.camera_id);
  if (!r.ok()) return Fail(r.status());
  return Emit(g, JsonArray(r->versions()), [&] { PrintModels(*r); });
}

int Show(const ModelOptions& o, const Globals& g, Client& client) {
  return ShowModel(client.GetModel(o.camera_id, o.version), g);
}

// One figure of two versions.
struct DiffRow {
  const char* name;
  double a, b;
};

std::vector<DiffRow> DiffRows(const v1::ModelVersion& a, const v1::ModelVersion& b) {
  return {
      {"samples", double(a.sample_count()), double(b.sample_count())},
      {"light ranges", double(a.ranges_size()), double(b.ranges_size())},
      {"raw MAE mm", a.raw().mae_mm(), b.raw().mae_mm()},
      {"per-range MAE mm", a.ranged().mae_mm(), b.ranged().mae_mm()},
      {"per-range R2", a.ranged().r2(), b.ranged().r2()},
      {"simple MAE mm", a.simple().figures().mae_mm(), b.simple().figures().mae_mm()},
      {"held-out per-range MAE mm", a.holdout().ranged().mae_mm(),
       b.holdout().ranged().mae_mm()},
      {"held-out simple MAE mm", a.holdout().simple().mae_mm(),
       b.holdout().simple().mae_mm()},
  };
}

// Both versions in full and, per figure, a, b and the change.
json DiffJson(const v1::ModelVersion& a, const v1::ModelVersion& b) {
  json figures = json::object();
  for (const DiffRow& r : DiffRows(a, b))
    figures[r.name] = {{"a", r.a}, {"b", r.b}, {"delta", r.b - r.a}};
  return {{"a", ToJson(a)}, {"b", ToJson(b)}, {"figures", figures}};
}

void PrintDiff(const std::string& camera_id, const v1::ModelVersion& a,
               const v1::ModelVersion& b) {
  Print("camera {}  {:<28} {:>12} {:>12} {:>12}\n", camera_id, "",
        fmt::format("v{}", a.version()), fmt::format("v{}", b.version()), "change");
  Print("  {:<38} {:>12} {:>12}\n", "light ranges (lux)",
        BoundariesText(a.boundaries_lux()), BoundariesText(b.boundaries_lux()));
  for (const DiffRow& r : DiffRows(a, b)) {
    Print("  {:<38} {:>12.4g} {:>12.4g} {:>+12.4g}\n", r.name, r.a, r.b, r.b - r.a);
  }
}

// Two versions' figures side by side.
int Diff(const ModelOptions& o, const Globals& g, Client& client) {
  auto a = client.GetModel(o.camera_id, o.version);
  if (!a.ok()) return Fail(a.status());
  auto b = client.GetModel(o.camera_id, o.other_version);
  if (!b.ok()) return Fail(b.status());
  return Emit(g, DiffJson(*a, *b), [&] { PrintDiff(o.camera_id, *a, *b); });
}

int Delete(const ModelOptions& o, const Globals& g, Client& client) {
  Status s = client.DeleteModel(o.camera_id, o.version);
  if (!s.ok()) return Fail(s);
  return Emit(
      g, v1::DeleteModelResponse(), {{"camera_id", o.camera_id}, {"deleted", o.version}},
      [&] { Print("deleted version {} of camera {}\n", o.version, o.camera_id); });
}

int PrintAliasState(const Result<v1::AliasState>& r, const Globals& g) {
  return Emit(g, r, [](const v1::AliasState& a) {
    Print("camera {}: {} -> version {} (was {})\n", a.camera_id(), a.alias(), a.version(),
          a.previous_version());
  });
}

int Activate(const ModelOptions& o, const Globals& g, Client& client) {
  return PrintAliasState(client.ActivateModel(o.camera_id, o.version, o.alias), g);
}

// Production to the version another alias (say shadow) points at: one alias move, in
// production's history, so `models rollback` undoes it.
int Promote(const ModelOptions& o, const Globals& g, Client& client) {
  auto camera = client.GetCamera(o.camera_id);
  if (!camera.ok()) return Fail(camera.status());
  auto it = camera->aliases().find(o.from_alias);
  if (it == camera->aliases().end()) {
    return Fail(NotFound("camera '" + o.camera_id + "' has no alias '" +
                         o.from_alias.substr(0, 64) + "' to promote from"));
  }
  return PrintAliasState(client.ActivateModel(o.camera_id, it->second), g);
}

// The version behind --alias (default shadow) against --baseline (default production)
// on the same verifications.
int Compare(const ModelOptions& o, const Globals& g, Client& client) {
  auto since = ParseSince(o.since);
  if (!since.ok()) return Fail(since.status());
  v1::CompareRequest req;
  req.set_camera_id(o.camera_id);
  req.set_alias(o.alias);
  req.set_baseline_alias(o.baseline_alias);
  req.set_since_unix(*since);
  return Emit(g, client.Compare(req), PrintCompare);
}

int Rollback(const ModelOptions& o, const Globals& g, Client& client) {
  return PrintAliasState(client.RollbackModel(o.camera_id, o.alias), g);
}

int Export(const ModelOptions& o, const Globals& g, Client& client) {
  auto r = client.GetModel(o.camera_id, o.version);
  if (!r.ok()) return Fail(r.status());
  std::ofstream out(o.out_file, std::ios::binary | std::ios::trunc);
  out << ModelToJson(*r);
  out.close();
  if (!out) return Fail(Status(Code::kUnavailable, "cannot write '" + o.out_file + "'"));
  return Emit(g, json{{"file", o.out_file}, {"version", r->version()}}, [&] {
    Print("exported version {} of camera {} to {}\n", r->version(), o.camera_id,
          o.out_file);
  });
}

int Import(const ModelOptions& o, const Globals& g, Client& client) {
  auto text = ReadFile(o.file);
  if (!text.ok()) return Fail(text.status());
  auto model = ModelFromJson(*text);
  if (!model.ok()) {
    return Fail(Status(model.status().code(), o.file + ": " + model.status().message()));
  }
  return Emit(g, client.ImportModel(o.camera_id, *model, o.activate),
              [&](const v1::ModelVersion& m) {
                Print(
                    "imported {} as version {} of camera {} (trained as version {} of "
                    "{})\n",
                    o.file, m.version(), o.camera_id, m.origin().version(),
                    m.origin().camera_id());
              });
}

using Handler = int (*)(const ModelOptions&, const Globals&, Client&);

// A subcommand of `models` taking the camera id, with --json.
CLI::App* AddModelCommand(CLI::App& models, Globals& g,
                          const std::shared_ptr<ModelOptions>& o, const char* name,
                          const char* help, Handler handler) {
  auto* cmd = models.add_subcommand(name, help);
  cmd->add_option("id", o->camera_id)->required();
  OnParsed(cmd, g, [o, &g, handler](Client& c) { return handler(*o, g, c); });
  return cmd;
}

void AddSubcommands(CLI::App& models, Globals& g,
                    const std::shared_ptr<ModelOptions>& o) {
  auto add = [&](const char* name, const char* help, Handler handler) {
    return AddModelCommand(models, g, o, name, help, handler);
  };
  add("list", "list a camera's versions with their figures and aliases", List);
  add("show", "one version in full", Show)->add_option("version", o->version)->required();
  auto* diff = add("diff", "two versions' figures side by side", Diff);
  diff->add_option("v1", o->version)->required();
  diff->add_option("v2", o->other_version)->required();
  add("delete", "delete a version no alias points at", Delete)
      ->add_option("version", o->version)
      ->required();
  auto* activate =
      add("activate", "point an alias (default production) at a version", Activate);
  activate->add_option("version", o->version)->required();
  activate->add_option("--alias", o->alias, "alias name (default: production)");
  add("promote", "point production at the version another alias points at", Promote)
      ->add_option("--from", o->from_alias, "the alias to promote (say shadow)")
      ->required();
  auto* compare = add("compare",
                      "an alias's version (default shadow) against production on the "
                      "same verifications: MAE, coverage, the paired difference",
                      Compare);
  compare->add_option("--alias", o->alias, "the alias judged (default: shadow)");
  compare->add_option("--baseline", o->baseline_alias,
                      "the alias it is judged against (default: production)");
  compare->add_option("--since", o->since, kSinceHelp);
  add("rollback", "move an alias back to its previous version", Rollback)
      ->add_option("--alias", o->alias, "alias name (default: production)");
  auto* exp = add("export", "write a version to a JSON file", Export);
  exp->add_option("version", o->version)->required();
  exp->add_option("--out", o->out_file, "JSON file to write")->required();
  auto* imp =
      add("import", "store a version from a JSON file as the next version", Import);
  imp->add_option("file", o->file, "JSON file written by `models export`")->required();
  imp->add_flag("--activate", o->activate, "make it production");
}

}  // namespace

void AddModelCommands(CLI::App& app, Globals& g) {
  auto o = std::make_shared<ModelOptions>();
  auto* models = app.add_subcommand(
      "models",
      "model versions and aliases: list, show, diff, delete, activate, promote, compare, "
      "rollback, export, import (`models ID` lists)");
  models->add_option("id", o->camera_id,
                     "camera id (for `models ID`: list its versions)");
  models->add_option("--version", o->version,
                     "with `models ID`: show this version in full");
  models->add_flag("--json", g.json, "print exactly one JSON document");
  AddSubcommands(*models, g, o);
  models->callback([models, o, &g] {
    if (!models->get_subcommands().empty()) return;
    if (o->camera_id.empty())
      throw CLI::RequiredError("models: a camera id or a subcommand");
    g.action = [o, &g](Client& c) { return List(*o, g, c); };
  });
}

}  // namespace luxpose::cli
