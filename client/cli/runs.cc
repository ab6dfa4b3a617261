// upload, runs, delete-run: a camera's calibration runs.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "client/answer_json.h"
#include "client/cli/commands.h"
#include "client/text_output.h"
#include "formats/frame_manifest.h"
#include "formats/run_csv.h"

namespace luxpose::cli {
namespace {

using nlohmann::json;

struct RunOptions {
  std::string camera_id;
  std::string file;
  std::vector<std::string> frames_dirs;
  int drop_first = -1;  // not given: the server finds each stop's settled frames
  bool skip_invalid = false;
  std::string note;
  std::string idempotency_key;
  int64_t run_id = 0;
  std::string since;
};

// On a terminal (stderr), without --json: "sending stops: 34 of 174" on one line,
// rewritten as it goes and cleared at the end. Elsewhere nothing.
Client::UploadProgress ProgressOnTerminal(const Globals& g) {
  if (g.json || !isatty(STDERR_FILENO)) return nullptr;
  return [](size_t sent, size_t total) {
    std::fprintf(stderr, "\rsending stops: %zu of %zu", sent, total);
    if (sent == total) std::fprintf(stderr, "\r%40s\r", "");
    std::fflush(stderr);
  };
}

v1::RunHeader HeaderOf(const RunOptions& o) {
  v1::RunHeader header;
  header.set_camera_id(o.camera_id);
  header.set_note(o.note);
  header.set_skip_invalid(o.skip_invalid);
  header.set_idempotency_key(o.idempotency_key);
  return header;
}

// One folder of frames as one run; `key` its idempotency key.
Result<v1::UploadRunResponse> UploadFolder(const RunOptions& o, const std::string& dir,
                                           const std::string& key, const Globals& g,
                                           Client& client) {
  v1::RunHeader header = HeaderOf(o);
  header.set_idempotency_key(key);
  LUXPOSE_ASSIGN_OR_RETURN(auto stops, ReadFrameManifest(dir));
  header.set_source_file(std::filesystem::path(dir).filename().string() +
                         "/manifest.csv");
  if (o.drop_first >= 0) header.set_drop_first_frames(o.drop_first);
  return client.UploadFrameRun(header, stops, ProgressOnTerminal(g));
}

// The upload's JSON: a frame run's errors also carry "files", this command's name for
// their source from before the server quoted it.
json UploadJson(const v1::UploadRunResponse& r, bool frames) {
  json j = ToJson(r);
  if (frames) {
    for (auto& e : j["errors"]) e["files"] = e["source"];
  }
  return j;
}

int UploadCsv(const RunOptions& o, const Globals& g, Client& client) {
  v1::RunHeader header = HeaderOf(o);
  auto samples = ReadRunCsv(o.file);
  if (!samples.ok()) {
    return Fail(
        Status(samples.status().code(), o.file + ": " + samples.status().message()));
  }
  header.set_source_file(std::filesystem::path(o.file).filename().string());
  return Emit(g, client.UploadRun(header, *samples),
              [&](const v1::UploadRunResponse& r) { PrintUpload(r, o.camera_id); });
}

// Several folders: each its own run, whole or not at all; the others go on. The key of
// folder k (from 1) is KEY-k. One summary; exit 1 when any folder failed.
int UploadFolders(const RunOptions& o, const Globals& g, Client& client) {
  json runs = json::array();
  size_t stored = 0, samples = 0;
  const size_t n = o.frames_dirs.size();
  for (size_t k = 0; k < n; ++k) {
    const std::string& dir = o.frames_dirs[k];
    std::string key = o.idempotency_key;
    if (!key.empty() && n > 1) key += "-" + std::to_string(k + 1);
    auto r = UploadFolder(o, dir, key, g, client);
    if (!r.ok()) {
      Status s = r.status().Prefixed(dir + ": ", "folder", dir);
      if (g.json) {
        runs.push_back({{"folder", dir}, {"error", ErrorJson(s)}});
      } else {
        Fail(s);
      }
      continue;
    }
    ++stored;
    samples += static_cast<size_t>(r->accepted());
    if (n == 1 && g.json) return Emit(g, UploadJson(*r, true), [] {});
    json j = UploadJson(*r, true);
    j["folder"] = dir;
    runs.push_back(j);
    if (!g.json) {
      if (n > 1) Print("{}: ", dir);
      PrintUpload(*r, o.camera_id);
    }
  }
  const size_t failed = n - stored;
  Emit(g, json{{"runs", runs}, {"stored", stored}, {"failed", failed}}, [&] {
    if (n == 1) return;
    Print("{} of {} folders stored as runs ({} samples){}\n", stored, n, samples,
          failed > 0 ? fmt::format("; {} failed, nothing of them stored", failed) : "");
  });
  return failed == 0 ? 0 : 1;
}

int Upload(const RunOptions& o, const Globals& g, Client& client) {
  if (o.file.empty() == o.frames_dirs.empty()) {
    return Fail(
        InvalidArgument("give either a CSV file of poses or --frames DIR [DIR ...]"));
  }
  if (!o.file.empty()) return UploadCsv(o, g, client);
  return UploadFolders(o, g, client);
}

int Runs(const RunOptions& o, const Globals& g, Client& client) {
  auto r = client.ListRuns(o.camera_id);
  if (!r.ok()) return Fail(r.status());
  return Emit(g, JsonArray(r->runs()), [&] { PrintRuns(*r); });
}

// Copies the camera's verifications (since --since) into a new run.
int FromVerifications(const RunOptions& o, const Globals& g, Client& client) {
  auto since = ParseSince(o.since);
  if (!since.ok()) return Fail(since.status());
  v1::RunFromVerificationsRequest req;
  req.set_camera_id(o.camera_id);
  req.set_since_unix(*since);
  req.set_note(o.note);
  req.set_idempotency_key(o.idempotency_key);
  return Emit(g, client.RunFromVerifications(req),
              [&](const v1::UploadRunResponse& r) { PrintUpload(r, o.camera_id); });
}

int DeleteRun(const RunOptions& o, const Globals& g, Client& client) {
  auto r = client.DeleteRun(o.camera_id, o.run_id);
  if (!r.ok()) return Fail(r.status());
  return Emit(g, *r, {{"run_id", o.run_id}}, [&] {
    Print("deleted run {} of camera {} ({} samples)\n", o.run_id, o.camera_id,
          r->samples_deleted());
  });
}

}  // namespace

void AddRunCommands(CLI::App& app, Globals& g) {
  auto o = std::make_shared<RunOptions>();
  auto* upload = app.add_subcommand(
      "upload",
      "upload a calibration run: a CSV of measured poses, or --frames DIR [DIR ...]");
  upload->add_option("id", o->camera_id)->required();
  upload->add_option("file", o->file,
                     "CSV of a rail run, one row per stop, columns by header name in any "
                     "order: true_x_mm, true_y_mm, true_z_mm, measured_x_mm, "
                     "measured_y_mm, measured_z_mm, lux, and optionally stop "
                     "(data/acteck_cw760.csv is one)");
  upload->add_option("--frames", o->frames_dirs,
                     "folders of frames with manifest.csv, each stored as its own run "
                     "(whole or not at all; with --idempotency-key KEY, folder k's key "
                     "is KEY-k)");
  upload
      ->add_option("--drop-first", o->drop_first,
                   "frames to drop at the start of each stop, using all the others "
                   "(default: the server finds each stop's settled frames and leaves "
                   "out outliers)")
      ->check(CLI::NonNegativeNumber);
  upload->add_flag("--skip-invalid", o->skip_invalid,
                   "leave out invalid samples (rows, or stops whose frames show no "
                   "marker) instead of rejecting the run");
  upload->add_option("--note", o->note, "note stored with the run");
  upload->add_option("--idempotency-key", o->idempotency_key,
                     "a key of your choice: sent again, the first run is answered and "
                     "nothing is stored twice");
  OnParsed(upload, g, [o, &g](Client& c) { return Upload(*o, g, c); });

  auto* runs = app.add_subcommand(
      "runs",
      "list a camera's calibration runs (`runs ID`), or make one from-verifications");
  runs->add_option("id", o->camera_id, "camera id (for `runs ID`: list its runs)");
  runs->add_flag("--json", g.json, "print exactly one JSON document");
  auto* from = runs->add_subcommand(
      "from-verifications",
      "copy the camera's verifications into a new calibration run (each a stop of its "
      "own; the measured x or y stands in for a truth not given)");
  from->add_option("id", o->camera_id)->required();
  from->add_option("--since", o->since, kSinceHelp);
  from->add_option("--note", o->note, "note stored with the run");
  from->add_option("--idempotency-key", o->idempotency_key,
                   "a key of your choice: sent again, the first run is answered and "
                   "nothing is stored twice");
  OnParsed(from, g, [o, &g](Client& c) { return FromVerifications(*o, g, c); });
  runs->callback([runs, o, &g] {
    if (!runs->get_subcommands().empty()) return;
    if (o->camera_id.empty())
      throw CLI::RequiredError("runs: a camera id or a subcommand");
    g.action = [o, &g](Client& c) { return Runs(*o, g, c); };
  });
  auto* delete_run = app.add_subcommand("delete-run", "delete one calibration run");
  delete_run->add_option("id", o->camera_id)->required();
  delete_run->add_option("run", o->run_id)->required();
  OnParsed(delete_run, g, [o, &g](Client& c) { return DeleteRun(*o, g, c); });
}

}  // namespace luxpose::cli
