// The Store's database, cameras and calibration runs (model versions and aliases are
// in store_versions.cc).
#include "storage/store.h"

#include <charconv>
#include <set>
#include <sstream>

#include "common/clock.h"
#include "common/text.h"
#include "storage/columns.h"
#include "storage/copy_rows.h"
#include "storage/migrations.h"
#include "storage/store_rows.h"

namespace luxpose::storage {
namespace {

// Distortion terms as stored: JoinNumbers's "k1,k2,...", empty for none.
Result<std::vector<double>> SplitNumbers(const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (!text.empty() && std::getline(in, item, ',')) {
    double v = 0;
    const char* end = item.data() + item.size();
    auto [ptr, ec] = std::from_chars(item.data(), end, v);
    if (ec != std::errc() || ptr != end) return Internal("not a number list: " + text);
    out.push_back(v);
  }
  return out;
}

Result<std::vector<double>> ReadBoundaries(const std::string& text) {
  return ParseBoundaries(text);
}

constexpr Columns<22> kCamera{{"id",
                               "cell_id",
                               "description",
                               "boundaries_lux",
                               "min_samples_per_range",
                               "created_at",
                               "fx",
                               "fy",
                               "cx",
                               "cy",
                               "k1",
                               "k2",
                               "p1",
                               "p2",
                               "k3",
                               "image_width",
                               "image_height",
                               "marker_dictionary",
                               "marker_ids",
                               "marker_mm",
                               "distortion",
                               "distortion_model"}};

// A camera stored before schema 8 has its five terms in k1..k3 only.
Result<Intrinsics> ReadIntrinsics(const Statement& s, const std::string& camera_id) {
  Intrinsics in{s.Double(kCamera["fx"]),
                s.Double(kCamera["fy"]),
                s.Double(kCamera["cx"]),
                s.Double(kCamera["cy"]),
                {},
                static_cast<int>(s.Int(kCamera["image_width"])),
                static_cast<int>(s.Int(kCamera["image_height"]))};
  if (s.IsNull(kCamera["distortion"])) {
    in.distortion = {s.Double(kCamera["k1"]), s.Double(kCamera["k2"]),
                     s.Double(kCamera["p1"]), s.Double(kCamera["p2"]),
                     s.Double(kCamera["k3"])};
    return in;
  }
  auto terms = SplitNumbers(s.Text(kCamera["distortion"]));
  auto model = ParseDistortionModel(s.Text(kCamera["distortion_model"]));
  if (!terms.ok() || !model)
    return Internal("stored camera " + camera_id + ": unreadable distortion");
  in.distortion = *terms;
  in.model = *model;
  return in;
}

void BindVision(Statement& s, const VisionConfig& vision) {
  const Intrinsics& in = vision.intrinsics;
  s.Bind(kCamera.Param("fx"), in.fx).Bind(kCamera.Param("fy"), in.fy);
  s.Bind(kCamera.Param("cx"), in.cx).Bind(kCamera.Param("cy"), in.cy);
  // k1..k3 keep the first five terms readable by a server before schema 8.
  constexpr int kFirstTerm = kCamera.Param("k1");
  static_assert(kCamera.Param("k3") == kFirstTerm + 4);
  for (int k = 0; k < 5; ++k) s.Bind(kFirstTerm + k, in.Coefficient(k));
  s.Bind(kCamera.Param("image_width"), int64_t{in.width});
  s.Bind(kCamera.Param("image_height"), int64_t{in.height});
  s.Bind(kCamera.Param("marker_dictionary"), vision.marker.dictionary);
  s.Bind(kCamera.Param("marker_ids"), JoinIds(vision.marker.ids));
  s.Bind(kCamera.Param("marker_mm"), vision.marker.side_mm);
  s.Bind(kCamera.Param("distortion"), JoinNumbers(in.distortion));
  s.Bind(kCamera.Param("distortion_model"), std::string(DistortionModelName(in.model)));
}

Result<Camera> ReadCamera(const Statement& s) {
  Camera c;
  c.id = s.Text(kCamera["id"]);
  c.cell_id = s.Text(kCamera["cell_id"]);
  c.description = s.Text(kCamera["description"]);
  auto boundaries = ReadBoundaries(s.Text(kCamera["boundaries_lux"]));
  if (!boundaries.ok())
    return Internal("stored camera " + c.id + ": " + boundaries.status().message());
  c.boundaries_lux = *boundaries;
  c.min_samples_per_range =
      static_cast<uint32_t>(s.Int(kCamera["min_samples_per_range"]));
  c.created_at_unix = s.Int(kCamera["created_at"]);
  if (!s.IsNull(kCamera["fx"])) {
    VisionConfig v;
    LUXPOSE_ASSIGN_OR_RETURN(v.intrinsics, ReadIntrinsics(s, c.id));
    v.marker.dictionary = s.Text(kCamera["marker_dictionary"]);
    for (int64_t id : SplitIds(s.Text(kCamera["marker_ids"])))
      v.marker.ids.push_back(static_cast<int>(id));
    v.marker.side_mm = s.Double(kCamera["marker_mm"]);
    c.vision = v;
  }
  return c;
}

constexpr Columns<11> kRun{{"id", "camera_id", "note", "source_file", "created_at",
                            "sample_count", "lux_min", "lux_max", "measured_z_min_mm",
                            "measured_z_max_mm", "idempotency_key"}};

Run ReadRun(const Statement& s) {
  Run r;
  r.id = s.Int(kRun["id"]);
  r.camera_id = s.Text(kRun["camera_id"]);
  r.meta.note = s.Text(kRun["note"]);
  r.meta.source_file = s.Text(kRun["source_file"]);
  r.created_at_unix = s.Int(kRun["created_at"]);
  r.samples = s.Int(kRun["sample_count"]);
  r.lux_min = s.Double(kRun["lux_min"]);
  r.lux_max = s.Double(kRun["lux_max"]);
  r.measured_z_min_mm = s.Double(kRun["measured_z_min_mm"]);
  r.measured_z_max_mm = s.Double(kRun["measured_z_max_mm"]);
  if (!s.IsNull(kRun["idempotency_key"]))
    r.meta.idempotency_key = s.Text(kRun["idempotency_key"]);
  return r;
}

}  // namespace

Result<std::unique_ptr<Store>> Store::Open(const std::string& path) {
  LUXPOSE_ASSIGN_OR_RETURN(auto db, Database::Open(path));
  std::unique_ptr<Store> store(new Store(std::move(db)));
  LUXPOSE_RETURN_IF_ERROR(store->Migrate());
  LUXPOSE_RETURN_IF_ERROR(store->DeleteIncompleteRuns());
  return store;
}

int Store::SchemaVersion() const {
  return static_cast<int>(Migrations(db_.dialect()).size());
}

Result<int> Store::AppliedSchemaVersion() {
  std::lock_guard lock(mu_);
  return db_.SchemaVersion();
}

Status Store::Migrate() {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_ASSIGN_OR_RETURN(auto applied, db_.SchemaVersion());
  const auto& migrations = Migrations(db_.dialect());
  const int latest = static_cast<int>(migrations.size());
  if (applied > latest) {
    return Status(Code::kFailedPrecondition,
                  "database schema version " + std::to_string(applied) +
                      " is newer than this build's " + std::to_string(latest));
  }
  // An up-to-date database is not written at all (the transaction rolls back).
  if (applied == latest) return Status::Ok();
  for (int i = applied; i < latest; ++i) {
    LUXPOSE_RETURN_IF_ERROR(db_.Exec(migrations[i]));
  }
  LUXPOSE_RETURN_IF_ERROR(db_.SetSchemaVersion(latest));
  return txn.Commit();
}

Status Store::NotifyModelsChanged(const std::string& camera_id) {
  if (db_.dialect() != Dialect::kPostgres) return Status::Ok();
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare(std::string("SELECT pg_notify('") + kModelsChannel + "', ?)"));
  s.Bind(1, camera_id);
  return s.Run();
}

Status Store::RequireCamera(const std::string& camera_id) {
  // On PostgreSQL the camera's row is locked for the rest of the transaction: writes to
  // one camera from several replicas (versions, alias moves, runs) take turns. SQLite's
  // BEGIN IMMEDIATE already lets one writer in at a time.
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare(db_.dialect() == Dialect::kPostgres
                              ? "SELECT 1 FROM cameras WHERE id = ? FOR UPDATE"
                              : "SELECT 1 FROM cameras WHERE id = ?"));
  s.Bind(1, camera_id);
  if (s.Step()) return Status::Ok();
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return NotFound("camera '" + camera_id + "' is not registered",
                  ErrorInfo{"CAMERA_NOT_FOUND", {}});
}

Result<Camera> Store::CreateCamera(Camera camera) {
  std::lock_guard lock(mu_);
  camera.created_at_unix = NowUnix();
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  if (RequireCamera(camera.id).ok()) {
    return AlreadyExists("camera '" + camera.id + "' is already registered");
  }
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare("INSERT INTO cameras (" + kCamera.List() + ") VALUES (" +
                          kCamera.Placeholders() + ")"));
  s.Bind(kCamera.Param("id"), camera.id).Bind(kCamera.Param("cell_id"), camera.cell_id);
  s.Bind(kCamera.Param("description"), camera.description);
  s.Bind(kCamera.Param("boundaries_lux"), FormatBoundaries(camera.boundaries_lux));
  s.Bind(kCamera.Param("min_samples_per_range"), int64_t{camera.min_samples_per_range});
  s.Bind(kCamera.Param("created_at"), camera.created_at_unix);
  if (camera.vision) BindVision(s, *camera.vision);
  LUXPOSE_RETURN_IF_ERROR(s.Run());
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return camera;
}

Result<Camera> Store::GetCamera(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare("SELECT " + kCamera.List() + " FROM cameras WHERE id = ?"));
  s.Bind(1, camera_id);
  if (s.Step()) return ReadCamera(s);
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return NotFound("camera '" + camera_id + "' is not registered",
                  ErrorInfo{"CAMERA_NOT_FOUND", {}});
}

Result<Camera> Store::SetImageSizeIfUnset(const std::string& camera_id, int width,
                                          int height) {
  {
    std::lock_guard lock(mu_);
    LUXPOSE_ASSIGN_OR_RETURN(
        auto s, db_.Prepare("UPDATE cameras SET image_width = ?, image_height = ? "
                            "WHERE id = ? AND fx IS NOT NULL AND image_width = 0"));
    s.Bind(1, int64_t{width}).Bind(2, int64_t{height}).Bind(3, camera_id);
    LUXPOSE_RETURN_IF_ERROR(s.Run());
  }
  return GetCamera(camera_id);
}

Result<std::vector<Camera>> Store::ListCameras(const std::string& cell_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare("SELECT " + kCamera.List() +
                          " FROM cameras WHERE ?1 = '' OR cell_id = ?1 ORDER BY id"));
  s.Bind(1, cell_id);
  std::vector<Camera> out;
  while (s.Step()) {
    LUXPOSE_ASSIGN_OR_RETURN(auto c, ReadCamera(s));
    out.push_back(std::move(c));
  }
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return out;
}

Result<CameraDeletion> Store::DeleteCamera(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto counts,
      db_.Prepare(
          "SELECT (SELECT COUNT(*) FROM runs WHERE camera_id = ?1 AND complete = 1), "
          "(SELECT COALESCE(SUM(sample_count), 0) FROM runs WHERE camera_id = ?1 AND "
          "complete = 1), "
          "(SELECT COUNT(*) FROM model_versions WHERE camera_id = ?1)"));
  counts.Bind(1, camera_id);
  if (!counts.Step()) return db_.Error("count");
  CameraDeletion d{counts.Int(0), counts.Int(1), counts.Int(2)};
  LUXPOSE_ASSIGN_OR_RETURN(auto del, db_.Prepare("DELETE FROM cameras WHERE id = ?"));
  del.Bind(1, camera_id);
  LUXPOSE_RETURN_IF_ERROR(del.Run());
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(camera_id));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return d;
}

Result<int64_t> Store::InsertRunRow(const std::string& camera_id, const RunMeta& meta,
                                    bool complete) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto ins,
      db_.Prepare(
          "INSERT INTO runs (camera_id, note, source_file, created_at, sample_count, "
          "lux_min, lux_max, measured_z_min_mm, measured_z_max_mm, complete) "
          "VALUES (?, ?, ?, ?, 0, 0, 0, 0, 0, ?) RETURNING id"));
  ins.Bind(1, camera_id).Bind(2, meta.note).Bind(3, meta.source_file);
  ins.Bind(4, NowUnix()).Bind(5, int64_t{complete ? 1 : 0});
  if (!ins.Step()) {
    LUXPOSE_RETURN_IF_ERROR(ins.status());
    return db_.Error("insert run");
  }
  int64_t id = ins.Int(0);
  LUXPOSE_RETURN_IF_ERROR(ins.Run());  // finish the statement
  return id;
}

namespace {

constexpr const char* kSampleColumns =
    "run_id, row, stop, measured_x_mm, measured_y_mm, measured_z_mm, lux, true_x_mm, "
    "true_y_mm, true_z_mm, frames, frames_used, frames_found, x_spread_mm, y_spread_mm, "
    "z_spread_mm, reprojection_px, ambiguity, frames_outliers";

// The samples as COPY rows, in kSampleColumns' order.
CopyRows SampleRows(int64_t run_id, int64_t first_row,
                    const std::vector<Sample>& samples) {
  CopyRows rows;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    rows.Int(run_id).Int(first_row + static_cast<int64_t>(i));
    rows.Int(s.stop ? std::optional<int64_t>(*s.stop) : std::nullopt);
    rows.Double(s.measured.x_mm).Double(s.measured.y_mm).Double(s.measured.z_mm);
    rows.Double(s.measured.lux).Double(s.true_x_mm).Double(s.true_y_mm);
    rows.Double(s.true_z_mm);
    if (s.detection) {
      const DetectionStats& d = *s.detection;
      rows.Int(int64_t{d.frames})
          .Int(int64_t{d.frames_used})
          .Int(int64_t{d.frames_found});
      rows.Double(d.x_spread_mm).Double(d.y_spread_mm).Double(d.z_spread_mm);
      rows.Double(d.reprojection_px).Double(d.ambiguity).Int(int64_t{d.frames_outliers});
    } else {
      for (int k = 0; k < 9; ++k) rows.Null();
    }
    rows.EndRow();
  }
  return rows;
}

}  // namespace

Status Store::InsertSamples(int64_t run_id, int64_t first_row,
                            const std::vector<Sample>& samples) {
  // PostgreSQL: one COPY per batch instead of a round trip per row.
  if (db_.dialect() == Dialect::kPostgres)
    return db_.CopyIn("samples", kSampleColumns,
                      SampleRows(run_id, first_row, samples).Take());
  LUXPOSE_ASSIGN_OR_RETURN(
      auto row,
      db_.Prepare(std::string("INSERT INTO samples (") + kSampleColumns +
                  ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    row.Reset();
    row.Bind(1, run_id).Bind(2, first_row + static_cast<int64_t>(i));
    row.Bind(3, s.stop ? std::optional<int64_t>(*s.stop) : std::nullopt);
    row.Bind(4, s.measured.x_mm).Bind(5, s.measured.y_mm).Bind(6, s.measured.z_mm);
    row.Bind(7, s.measured.lux).Bind(8, s.true_x_mm).Bind(9, s.true_y_mm);
    row.Bind(10, s.true_z_mm);
    if (s.detection) {
      const DetectionStats& d = *s.detection;
      row.Bind(11, int64_t{d.frames}).Bind(12, int64_t{d.frames_used});
      row.Bind(13, int64_t{d.frames_found})
          .Bind(14, d.x_spread_mm)
          .Bind(15, d.y_spread_mm);
      row.Bind(16, d.z_spread_mm).Bind(17, d.reprojection_px).Bind(18, d.ambiguity);
      row.Bind(19, int64_t{d.frames_outliers});
    } else {
      for (int k = 11; k <= 19; ++k) row.BindNull(k);
    }
    LUXPOSE_RETURN_IF_ERROR(row.Run());
  }
  return Status::Ok();
}

Result<std::optional<Run>> Store::FindRunByKey(const std::string& camera_id,
                                               const std::string& idempotency_key) {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare("SELECT " + kRun.List() +
                          " FROM runs WHERE camera_id = ? AND idempotency_key = ? AND "
                          "complete = 1"));
  s.Bind(1, camera_id).Bind(2, idempotency_key);
  if (s.Step()) return std::optional<Run>(ReadRun(s));
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return std::optional<Run>();
}

Result<Run> Store::CompleteRunRow(int64_t run_id, int64_t samples, const Span& span,
                                  const std::string& idempotency_key) {
  if (!idempotency_key.empty()) {
    // The key is taken when a complete run of the same camera has it.
    LUXPOSE_ASSIGN_OR_RETURN(
        auto taken,
        db_.Prepare("SELECT id FROM runs WHERE idempotency_key = ? AND "
                    "complete = 1 AND camera_id = (SELECT camera_id FROM runs "
                    "WHERE id = ?)"));
    taken.Bind(1, idempotency_key).Bind(2, run_id);
    if (taken.Step()) {
      return AlreadyExists("run " + std::to_string(taken.Int(0)) +
                           " was stored with this idempotency_key");
    }
    LUXPOSE_RETURN_IF_ERROR(taken.status());
  }
  LUXPOSE_ASSIGN_OR_RETURN(
      auto up, db_.Prepare("UPDATE runs SET complete = 1, sample_count = ?, lux_min = ?, "
                           "lux_max = ?, measured_z_min_mm = ?, measured_z_max_mm = ?, "
                           "idempotency_key = ? WHERE id = ? AND complete = 0"));
  up.Bind(1, samples).Bind(2, span.lux_min).Bind(3, span.lux_max);
  up.Bind(4, span.z_min_mm).Bind(5, span.z_max_mm);
  if (idempotency_key.empty()) {
    up.BindNull(6);
  } else {
    up.Bind(6, idempotency_key);
  }
  up.Bind(7, run_id);
  LUXPOSE_RETURN_IF_ERROR(up.Run());
  if (db_.Changes() != 1)
    return Aborted("run " + std::to_string(run_id) +
                   " is gone: it was deleted meanwhile");
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare("SELECT " + kRun.List() + " FROM runs WHERE id = ?"));
  s.Bind(1, run_id);
  if (!s.Step()) return db_.Error("read run back");
  return ReadRun(s);
}

Result<Run> Store::InsertRun(const std::string& camera_id, const RunMeta& meta,
                             const std::vector<Sample>& samples) {
  if (samples.empty()) return InvalidArgument("a run needs at least one sample");
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto id, InsertRunRow(camera_id, meta, false));
  LUXPOSE_RETURN_IF_ERROR(InsertSamples(id, 0, samples));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto run, CompleteRunRow(id, static_cast<int64_t>(samples.size()), SpanOf(samples),
                               meta.idempotency_key));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return run;
}

Result<int64_t> Store::BeginRun(const std::string& camera_id, const RunMeta& meta) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto id, InsertRunRow(camera_id, meta, false));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return id;
}

Status Store::AppendSamples(int64_t run_id, int64_t first_row,
                            const std::vector<Sample>& samples) {
  std::lock_guard lock(mu_);
  // Not durable on its own: the commit of CompleteRun makes the whole run durable at
  // once, and a run that never completes is deleted on the next open.
  Transaction txn(db_, Transaction::Durability::kDeferred);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  // On PostgreSQL the run is locked against deletion until the samples are in: no
  // foreign key checks them row by row (see its migration 8).
  LUXPOSE_ASSIGN_OR_RETURN(
      auto live, db_.Prepare(db_.dialect() == Dialect::kPostgres
                                 ? "SELECT 1 FROM runs WHERE id = ? AND complete = 0 FOR "
                                   "KEY SHARE"
                                 : "SELECT 1 FROM runs WHERE id = ? AND complete = 0"));
  live.Bind(1, run_id);
  if (!live.Step()) {
    LUXPOSE_RETURN_IF_ERROR(live.status());
    return Aborted("run " + std::to_string(run_id) +
                   " is gone: its camera was deleted meanwhile");
  }
  LUXPOSE_RETURN_IF_ERROR(InsertSamples(run_id, first_row, samples));
  return txn.Commit();
}

Result<Run> Store::CompleteRun(int64_t run_id, int64_t samples, const Span& span,
                               const std::string& idempotency_key) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_ASSIGN_OR_RETURN(auto run,
                           CompleteRunRow(run_id, samples, span, idempotency_key));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return run;
}

Status Store::AbandonRun(int64_t run_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(auto del,
                           db_.Prepare("DELETE FROM runs WHERE id = ? AND complete = 0"));
  del.Bind(1, run_id);
  return del.Run();
}

Status Store::DeleteIncompleteRuns() {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto any, db_.Prepare("SELECT EXISTS (SELECT 1 FROM runs WHERE complete = 0)"));
  if (!any.Step()) return db_.Error("look for incomplete runs");
  if (any.Int(0) == 0) return Status::Ok();  // nothing to do: write nothing
  return db_.Exec("DELETE FROM runs WHERE complete = 0");
}

Result<std::vector<Run>> Store::ListRuns(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare("SELECT " + kRun.List() +
                          " FROM runs WHERE camera_id = ? AND complete = 1 ORDER BY id"));
  s.Bind(1, camera_id);
  std::vector<Run> out;
  while (s.Step()) out.push_back(ReadRun(s));
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return out;
}

Result<int64_t> Store::DeleteRun(const std::string& camera_id, int64_t run_id) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto s, db_.Prepare("SELECT sample_count FROM runs WHERE id = "
                                               "? AND camera_id = ? AND complete = 1"));
  s.Bind(1, run_id).Bind(2, camera_id);
  if (!s.Step()) {
    LUXPOSE_RETURN_IF_ERROR(s.status());
    return NotFound("run " + std::to_string(run_id) + " is not a run of camera '" +
                    camera_id + "'");
  }
  int64_t count = s.Int(0);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto del, db_.Prepare("DELETE FROM runs WHERE id = ? AND camera_id = ?"));
  del.Bind(1, run_id).Bind(2, camera_id);
  LUXPOSE_RETURN_IF_ERROR(del.Run());
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return count;
}

Result<TrainingSet> Store::LoadTrainingSet(const std::string& camera_id,
                                           const std::vector<int64_t>& run_ids) {
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto runs,
      db_.Prepare(
          "SELECT id FROM runs WHERE camera_id = ? AND complete = 1 ORDER BY id"));
  runs.Bind(1, camera_id);
  std::set<int64_t> owned;
  while (runs.Step()) owned.insert(runs.Int(0));
  LUXPOSE_RETURN_IF_ERROR(runs.status());

  TrainingSet set;
  if (run_ids.empty()) {
    set.run_ids.assign(owned.begin(), owned.end());
  } else {
    std::set<int64_t> wanted(run_ids.begin(), run_ids.end());
    for (int64_t id : wanted) {
      if (!owned.count(id)) {
        return NotFound("run " + std::to_string(id) + " is not a run of camera '" +
                        camera_id + "'");
      }
    }
    set.run_ids.assign(wanted.begin(), wanted.end());
  }

  LUXPOSE_ASSIGN_OR_RETURN(
      auto s,
      db_.Prepare(
          "SELECT stop, measured_x_mm, measured_y_mm, measured_z_mm, lux, true_x_mm, "
          "true_y_mm, true_z_mm, frames, frames_used, frames_found, x_spread_mm, "
          "y_spread_mm, "
          "z_spread_mm, reprojection_px, ambiguity, frames_outliers FROM samples WHERE "
          "run_id = ? ORDER "
          "BY "
          "row"));
  for (int64_t id : set.run_ids) {
    s.Reset();
    s.Bind(1, id);
    while (s.Step()) {
      Sample x;
      if (!s.IsNull(0)) x.stop = static_cast<int32_t>(s.Int(0));
      x.measured = {s.Double(1), s.Double(2), s.Double(3), s.Double(4)};
      x.true_x_mm = s.Double(5);
      x.true_y_mm = s.Double(6);
      x.true_z_mm = s.Double(7);
      if (!s.IsNull(8)) {
        x.detection = DetectionStats{static_cast<int32_t>(s.Int(8)),
                                     static_cast<int32_t>(s.Int(9)),
                                     static_cast<int32_t>(s.Int(10)),
                                     s.Double(11),
                                     s.Double(12),
                                     s.Double(13),
                                     s.Double(14),
                                     s.Double(15)};
        if (!s.IsNull(16)) x.detection->frames_outliers = static_cast<int32_t>(s.Int(16));
      }
      set.samples.push_back(x);
    }
    LUXPOSE_RETURN_IF_ERROR(s.status());
  }
  return set;
}

}  // namespace luxpose::storage
