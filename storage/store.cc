#include "storage/store.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "common/clock.h"
#include "common/text.h"
#include "model/regression.h"
#include "model/version_checks.h"
#include "storage/columns.h"
#include "storage/copy_rows.h"
#include "storage/migrations.h"
#include "storage/version_details.h"

namespace luxpose::storage {
namespace {

template <typename Int>
std::string JoinIds(const std::vector<Int>& ids) {
  std::string out;
  for (size_t i = 0; i < ids.size(); ++i) out += (i ? "," : "") + std::to_string(ids[i]);
  return out;
}

std::vector<int64_t> SplitIds(const std::string& text) {
  std::vector<int64_t> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stoll(item));
  return out;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? "," : "") + names[i];
  return out;
}

std::vector<std::string> SplitNames(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

// SQLite stores NaN as NULL; read it back as NaN.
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

// An R² stored as NULL (undefined, by builds before it read 0 there) reads as 0.
double StoredR2(const Statement& s, int column) {
  return s.IsNull(column) ? 0.0 : s.Double(column);
}

std::optional<double> Finite(double v) {
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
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

constexpr Columns<22> kRangeModel{{"camera_id",
                                   "version",
                                   "range_index",
                                   "lux_lo",
                                   "lux_hi",
                                   "samples",
                                   "skipped_reason",
                                   "intercept",
                                   "coef_x",
                                   "coef_y",
                                   "coef_z",
                                   "coef_lux",
                                   "dropped_features",
                                   "lux_min",
                                   "lux_max",
                                   "measured_z_min_mm",
                                   "measured_z_max_mm",
                                   "fit_samples",
                                   "r2",
                                   "mae_mm",
                                   "rmse_mm",
                                   "reduction_pct"}};

Status WriteFit(Statement& s, const std::string& camera_id, int64_t version, int index,
                double lux_lo, double lux_hi, size_t samples, const std::string& skipped,
                const std::optional<LinearFit>& fit) {
  const auto& c = kRangeModel;
  s.Reset();
  s.Bind(c.Param("camera_id"), camera_id).Bind(c.Param("version"), version);
  s.Bind(c.Param("range_index"), int64_t{index}).Bind(c.Param("lux_lo"), lux_lo);
  s.Bind(c.Param("lux_hi"), Finite(lux_hi));
  s.Bind(c.Param("samples"), static_cast<int64_t>(samples));
  s.Bind(c.Param("skipped_reason"), skipped);
  if (fit) {
    const LinearFit& f = *fit;
    s.Bind(c.Param("intercept"), f.coef.intercept).Bind(c.Param("coef_x"), f.coef.x);
    s.Bind(c.Param("coef_y"), f.coef.y).Bind(c.Param("coef_z"), f.coef.z);
    s.Bind(c.Param("coef_lux"), f.coef.lux);
    s.Bind(c.Param("dropped_features"), JoinNames(f.dropped_features));
    s.Bind(c.Param("lux_min"), f.span.lux_min).Bind(c.Param("lux_max"), f.span.lux_max);
    s.Bind(c.Param("measured_z_min_mm"), f.span.z_min_mm);
    s.Bind(c.Param("measured_z_max_mm"), f.span.z_max_mm);
    s.Bind(c.Param("fit_samples"), static_cast<int64_t>(f.figures.samples));
    s.Bind(c.Param("r2"), Finite(f.figures.r2)).Bind(c.Param("mae_mm"), f.figures.mae_mm);
    s.Bind(c.Param("rmse_mm"), f.figures.rmse_mm);
    s.Bind(c.Param("reduction_pct"), f.figures.reduction_pct);
  }
  return s.Run();
}

std::optional<LinearFit> ReadFit(const Statement& s) {
  const auto& c = kRangeModel;
  if (s.IsNull(c["intercept"])) return std::nullopt;
  LinearFit f;
  f.coef = {s.Double(c["intercept"]), s.Double(c["coef_x"]), s.Double(c["coef_y"]),
            s.Double(c["coef_z"]), s.Double(c["coef_lux"])};
  f.dropped_features = SplitNames(s.Text(c["dropped_features"]));
  f.span = {s.Double(c["lux_min"]), s.Double(c["lux_max"]),
            s.Double(c["measured_z_min_mm"]), s.Double(c["measured_z_max_mm"])};
  f.figures.samples = static_cast<size_t>(s.Int(c["fit_samples"]));
  f.figures.r2 = StoredR2(s, c["r2"]);
  f.figures.mae_mm = s.Double(c["mae_mm"]);
  f.figures.rmse_mm = s.Double(c["rmse_mm"]);
  f.figures.reduction_pct = s.Double(c["reduction_pct"]);
  return f;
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
  return NotFound("camera '" + camera_id + "' is not registered");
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
  return NotFound("camera '" + camera_id + "' is not registered");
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

Result<int64_t> Store::NextVersionNumber(const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto bump, db_.Prepare("UPDATE cameras SET last_version = last_version + 1 "
                             "WHERE id = ? RETURNING last_version"));
  bump.Bind(1, camera_id);
  if (!bump.Step()) return db_.Error("version number");
  int64_t version = bump.Int(0);
  LUXPOSE_RETURN_IF_ERROR(bump.Run());
  return version;
}

Status Store::InsertVersionRow(const ModelVersion& model, int64_t version) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto v, db_.Prepare("INSERT INTO model_versions (camera_id, version, trained_at, "
                          "run_ids, boundaries_lux, sample_count, server_build, "
                          "holdout_scheme, holdout_folds, origin_camera_id, "
                          "origin_version, origin_server_build, origin_trained_at, "
                          "imported_at, details) "
                          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
  v.Bind(1, model.camera_id).Bind(2, version).Bind(3, model.trained_at_unix);
  v.Bind(4, JoinIds(model.run_ids))
      .Bind(5, FormatBoundaries(model.light_ranges.boundaries()));
  v.Bind(6, static_cast<int64_t>(model.sample_count)).Bind(7, model.server_build);
  if (model.origin) {
    const Origin& o = *model.origin;
    v.Bind(10, o.camera_id).Bind(11, o.version).Bind(12, o.server_build);
    v.Bind(13, o.trained_at_unix).Bind(14, o.imported_at_unix);
  }
  v.Bind(8, model.holdout.scheme).Bind(9, int64_t{model.holdout.folds});
  v.Bind(15, EncodeDetails(model));
  return v.Run();
}

Status Store::InsertRangeModels(const ModelVersion& model, int64_t version) {
  LUXPOSE_ASSIGN_OR_RETURN(auto fit,
                           db_.Prepare("INSERT INTO range_models (" + kRangeModel.List() +
                                       ") VALUES (" + kRangeModel.Placeholders() + ")"));
  LUXPOSE_RETURN_IF_ERROR(WriteFit(fit, model.camera_id, version, -1, 0,
                                   std::numeric_limits<double>::infinity(),
                                   model.sample_count, "", model.simple));
  for (const RangeModel& r : model.ranges) {
    LUXPOSE_RETURN_IF_ERROR(WriteFit(fit, model.camera_id, version, r.index, r.lux_lo,
                                     r.lux_hi, r.samples, r.skipped_reason, r.fit));
  }
  return Status::Ok();
}

Status Store::InsertFigures(const ModelVersion& model, int64_t version) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto fig,
      db_.Prepare("INSERT INTO version_figures VALUES (?, ?, ?, ?, ?, ?, ?, ?)"));
  const std::pair<const char*, const Figures*> figures[] = {
      {"raw", &model.raw},
      {"ranged", &model.ranged},
      {"holdout_raw", &model.holdout.raw},
      {"holdout_simple", &model.holdout.simple},
      {"holdout_ranged", &model.holdout.ranged}};
  for (const auto& [kind, f] : figures) {
    fig.Reset();
    fig.Bind(1, model.camera_id).Bind(2, version).Bind(3, std::string(kind));
    fig.Bind(4, static_cast<int64_t>(f->samples)).Bind(5, Finite(f->r2));
    fig.Bind(6, f->mae_mm).Bind(7, f->rmse_mm).Bind(8, f->reduction_pct);
    LUXPOSE_RETURN_IF_ERROR(fig.Run());
  }
  return Status::Ok();
}

Result<bool> Store::HasProduction(const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto prod, db_.Prepare("SELECT 1 FROM aliases WHERE camera_id = ? AND name = ?"));
  prod.Bind(1, camera_id).Bind(2, std::string(kProductionAlias));
  const bool found = prod.Step();
  LUXPOSE_RETURN_IF_ERROR(prod.status());
  return found;
}

Result<int64_t> Store::InsertModelVersion(const ModelVersion& model, bool activate,
                                          std::optional<AliasMove>* production_moved) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(model.camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(int64_t version, NextVersionNumber(model.camera_id));
  LUXPOSE_RETURN_IF_ERROR(InsertVersionRow(model, version));
  LUXPOSE_RETURN_IF_ERROR(InsertRangeModels(model, version));
  LUXPOSE_RETURN_IF_ERROR(InsertFigures(model, version));
  LUXPOSE_ASSIGN_OR_RETURN(bool has_production, HasProduction(model.camera_id));
  if (activate || !has_production) {
    LUXPOSE_ASSIGN_OR_RETURN(auto moved,
                             SetAliasLocked(model.camera_id, kProductionAlias, version));
    if (production_moved) *production_moved = moved;
  }
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(model.camera_id));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return version;
}

namespace {

// A row of model_versions (see SelectVersions), without its range models and figures.
Result<ModelVersion> ReadVersionRow(const std::string& camera_id, Statement& v) {
  ModelVersion m;
  m.camera_id = camera_id;
  m.version = v.Int(0);
  m.trained_at_unix = v.Int(1);
  m.run_ids = SplitIds(v.Text(2));
  auto boundaries = ParseBoundaries(v.Text(3));
  auto ranges = boundaries.ok() ? LightRanges::Make(*boundaries)
                                : Result<LightRanges>(boundaries.status());
  if (!ranges.ok())
    return Internal("stored version boundaries: " + ranges.status().message());
  m.light_ranges = *ranges;
  m.sample_count = static_cast<size_t>(v.Int(4));
  m.server_build = v.Text(5);
  m.holdout.scheme = v.Text(6);
  m.holdout.folds = static_cast<int>(v.Int(7));
  if (!v.IsNull(8)) {
    m.origin = Origin{v.Text(8), v.Int(9), v.Text(10), v.Int(11), v.Int(12)};
  }
  return m;
}

// The simple and range models of `m` from its range_models rows.
Status ReadRangeModels(Statement& fit, ModelVersion& m) {
  fit.Reset();
  fit.Bind(1, m.camera_id).Bind(2, m.version);
  while (fit.Step()) {
    const auto& c = kRangeModel;
    int index = static_cast<int>(fit.Int(c["range_index"]));
    if (index < 0) {
      auto simple = ReadFit(fit);
      if (!simple) return Internal("stored version lacks its simple model");
      m.simple = *simple;
      continue;
    }
    RangeModel r;
    r.index = index;
    r.lux_lo = fit.Double(c["lux_lo"]);
    r.lux_hi = fit.IsNull(c["lux_hi"]) ? std::numeric_limits<double>::infinity()
                                       : fit.Double(c["lux_hi"]);
    r.samples = static_cast<size_t>(fit.Int(c["samples"]));
    r.skipped_reason = fit.Text(c["skipped_reason"]);
    r.fit = ReadFit(fit);
    m.ranges.push_back(std::move(r));
  }
  LUXPOSE_RETURN_IF_ERROR(fit.status());
  if (m.ranges.size() != m.light_ranges.count()) {
    return Internal("stored version " + std::to_string(m.version) + " has " +
                    std::to_string(m.ranges.size()) + " range models for " +
                    std::to_string(m.light_ranges.count()) + " light ranges");
  }
  return Status::Ok();
}

// The figures of `m` from its version_figures rows.
Status ReadFigures(Statement& fig, ModelVersion& m) {
  fig.Reset();
  fig.Bind(1, m.camera_id).Bind(2, m.version);
  while (fig.Step()) {
    Figures f{static_cast<size_t>(fig.Int(1)), StoredR2(fig, 2), fig.Double(3),
              fig.Double(4), fig.Double(5)};
    std::string kind = fig.Text(0);
    if (kind == "raw") m.raw = f;
    if (kind == "ranged") m.ranged = f;
    if (kind == "holdout_raw") m.holdout.raw = f;
    if (kind == "holdout_simple") m.holdout.simple = f;
    if (kind == "holdout_ranged") m.holdout.ranged = f;
  }
  return fig.status();
}

// A stored version whole: its row, range models, figures and details.
Result<ModelVersion> ReadWholeVersion(const std::string& camera_id, Statement& v,
                                      Statement& fit, Statement& fig) {
  LUXPOSE_ASSIGN_OR_RETURN(ModelVersion m, ReadVersionRow(camera_id, v));
  LUXPOSE_RETURN_IF_ERROR(ReadRangeModels(fit, m));
  LUXPOSE_RETURN_IF_ERROR(ReadFigures(fig, m));
  if (!v.IsNull(13)) LUXPOSE_RETURN_IF_ERROR(DecodeDetails(v.Text(13), m));
  return m;
}

// The identity of a stored version, from the columns that cannot fail to read.
ModelVersion IdentityOf(const std::string& camera_id, Statement& v) {
  ModelVersion m;
  m.camera_id = camera_id;
  m.version = v.Int(0);
  m.trained_at_unix = v.Int(1);
  m.server_build = v.Text(5);
  return m;
}

// A stored version, checked as an import is; a quarantined stand-in, with why, when it
// cannot be read whole or fails its checks, so that one bad row never hides the rest.
ModelVersion ReadVersion(const std::string& camera_id, Statement& v, Statement& fit,
                         Statement& fig) {
  Result<ModelVersion> m = Internal("unreadable");
  try {
    m = ReadWholeVersion(camera_id, v, fit, fig);
  } catch (const std::exception& e) {
    m = Internal(std::string("unreadable: ") + e.what());
  }
  if (!m.ok()) return Quarantined(IdentityOf(camera_id, v), m.status().message());
  Status checked = CheckVersion(*m);
  if (!checked.ok()) return Quarantined(*m, "fails its checks: " + checked.message());
  return std::move(*m);
}

}  // namespace

Result<std::vector<ModelVersion>> Store::SelectVersions(const std::string& camera_id,
                                                        const std::string& where,
                                                        int64_t arg) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto v, db_.Prepare("SELECT version, trained_at, run_ids, boundaries_lux, "
                          "sample_count, server_build, holdout_scheme, holdout_folds, "
                          "origin_camera_id, origin_version, origin_server_build, "
                          "origin_trained_at, imported_at, details "
                          "FROM model_versions WHERE camera_id = ?1 " +
                          where + " ORDER BY version"));
  v.Bind(1, camera_id).Bind(2, arg);
  auto fit =
      db_.Prepare("SELECT " + kRangeModel.List() +
                  " FROM range_models WHERE camera_id = ? AND version = ? ORDER BY "
                  "range_index");
  auto fig = db_.Prepare(
      "SELECT kind, samples, r2, mae_mm, rmse_mm, reduction_pct FROM version_figures "
      "WHERE camera_id = ? AND version = ?");
  if (!fit.ok()) return fit.status();
  if (!fig.ok()) return fig.status();

  std::vector<ModelVersion> out;
  while (v.Step()) out.push_back(ReadVersion(camera_id, v, *fit, *fig));
  LUXPOSE_RETURN_IF_ERROR(v.status());
  return out;
}

Status Store::RequireVersion(const std::string& camera_id, int64_t version) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s,
      db_.Prepare("SELECT 1 FROM model_versions WHERE camera_id = ? AND version = ?"));
  s.Bind(1, camera_id).Bind(2, version);
  if (s.Step()) return Status::Ok();
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return NotFound("camera '" + camera_id + "' has no model version " +
                  std::to_string(version));
}

Result<AliasMove> Store::SetAliasLocked(const std::string& camera_id,
                                        const std::string& alias, int64_t version) {
  AliasMove move{camera_id, alias, version, 0};
  LUXPOSE_ASSIGN_OR_RETURN(
      auto before,
      db_.Prepare("SELECT version FROM aliases WHERE camera_id = ? AND name = ?"));
  before.Bind(1, camera_id).Bind(2, alias);
  if (before.Step()) move.previous_version = before.Int(0);
  LUXPOSE_RETURN_IF_ERROR(before.status());
  int64_t now = NowUnix();
  LUXPOSE_ASSIGN_OR_RETURN(
      auto set,
      db_.Prepare(
          "INSERT INTO aliases (camera_id, name, version, moved_at) VALUES (?, ?, ?, ?) "
          "ON CONFLICT (camera_id, name) DO UPDATE SET version = excluded.version, "
          "moved_at = excluded.moved_at"));
  set.Bind(1, camera_id).Bind(2, alias).Bind(3, version).Bind(4, now);
  LUXPOSE_RETURN_IF_ERROR(set.Run());
  LUXPOSE_ASSIGN_OR_RETURN(auto log,
                           db_.Prepare("INSERT INTO alias_moves (camera_id, name, "
                                       "version, moved_at) VALUES (?, ?, ?, ?)"));
  log.Bind(1, camera_id).Bind(2, alias).Bind(3, version).Bind(4, now);
  LUXPOSE_RETURN_IF_ERROR(log.Run());
  return move;
}

Result<AliasMove> Store::MoveAlias(const std::string& camera_id, const std::string& alias,
                                   int64_t version) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  LUXPOSE_RETURN_IF_ERROR(RequireVersion(camera_id, version));
  LUXPOSE_ASSIGN_OR_RETURN(auto move, SetAliasLocked(camera_id, alias, version));
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(camera_id));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return move;
}

Result<AliasMove> Store::RollbackAlias(const std::string& camera_id,
                                       const std::string& alias) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  // The live moves, newest first, skipping those whose version has been deleted since.
  LUXPOSE_ASSIGN_OR_RETURN(
      auto moves,
      db_.Prepare(
          "SELECT m.id, m.version FROM alias_moves m JOIN model_versions v "
          "ON v.camera_id = m.camera_id AND v.version = m.version "
          "WHERE m.camera_id = ? AND m.name = ? AND m.rolled_back = 0 ORDER BY m.id DESC "
          "LIMIT 2"));
  moves.Bind(1, camera_id).Bind(2, alias);
  std::vector<std::pair<int64_t, int64_t>> live;
  while (moves.Step()) live.emplace_back(moves.Int(0), moves.Int(1));
  LUXPOSE_RETURN_IF_ERROR(moves.status());
  if (live.size() < 2) {
    return FailedPrecondition("alias '" + alias + "' of camera '" + camera_id +
                              "' has no earlier version to roll back to");
  }
  LUXPOSE_ASSIGN_OR_RETURN(
      auto mark, db_.Prepare("UPDATE alias_moves SET rolled_back = 1 WHERE id = ?"));
  mark.Bind(1, live[0].first);
  LUXPOSE_RETURN_IF_ERROR(mark.Run());
  LUXPOSE_ASSIGN_OR_RETURN(auto set,
                           db_.Prepare("UPDATE aliases SET version = ?, moved_at = ? "
                                       "WHERE camera_id = ? AND name = ?"));
  set.Bind(1, live[1].second).Bind(2, NowUnix()).Bind(3, camera_id).Bind(4, alias);
  LUXPOSE_RETURN_IF_ERROR(set.Run());
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(camera_id));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return AliasMove{camera_id, alias, live[1].second, live[0].second};
}

Result<std::pair<int64_t, int64_t>> Store::CountRunsAndSamples() {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(auto s,
                           db_.Prepare("SELECT COUNT(*), COALESCE(SUM(sample_count), 0) "
                                       "FROM runs WHERE complete = 1"));
  if (!s.Step()) return db_.Error("count");
  return std::make_pair(s.Int(0), s.Int(1));
}

Result<std::vector<AliasMove>> Store::ListAliases(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s,
      db_.Prepare(
          "SELECT camera_id, name, version FROM aliases WHERE ?1 = '' OR camera_id = ?1 "
          "ORDER BY camera_id, name"));
  s.Bind(1, camera_id);
  std::vector<AliasMove> out;
  while (s.Step()) out.push_back({s.Text(0), s.Text(1), s.Int(2), 0});
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return out;
}

Status Store::DeleteModelVersion(const std::string& camera_id, int64_t version) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  LUXPOSE_RETURN_IF_ERROR(RequireVersion(camera_id, version));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto pointing,
      db_.Prepare(
          "SELECT name FROM aliases WHERE camera_id = ? AND version = ? ORDER BY name"));
  pointing.Bind(1, camera_id).Bind(2, version);
  std::string names;
  while (pointing.Step()) names += (names.empty() ? "" : ", ") + pointing.Text(0);
  LUXPOSE_RETURN_IF_ERROR(pointing.status());
  if (!names.empty()) {
    return FailedPrecondition("version " + std::to_string(version) + " of camera '" +
                              camera_id + "' is what " + names +
                              " points at; move the alias first");
  }
  LUXPOSE_ASSIGN_OR_RETURN(
      auto del,
      db_.Prepare("DELETE FROM model_versions WHERE camera_id = ? AND version = ?"));
  del.Bind(1, camera_id).Bind(2, version);
  LUXPOSE_RETURN_IF_ERROR(del.Run());
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(camera_id));
  return txn.Commit();
}

Result<ModelVersion> Store::GetModelVersion(const std::string& camera_id,
                                            int64_t version) {
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto found,
                           SelectVersions(camera_id, "AND version = ?2", version));
  if (found.empty()) {
    return NotFound("camera '" + camera_id + "' has no model version " +
                    std::to_string(version));
  }
  return std::move(found.front());
}

Result<std::vector<std::pair<std::string, int64_t>>> Store::ListVersionNumbers(
    const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare(camera_id.empty()
                              ? "SELECT camera_id, version FROM model_versions ORDER BY "
                                "camera_id, version"
                              : "SELECT camera_id, version FROM model_versions WHERE "
                                "camera_id = ? ORDER BY version"));
  if (!camera_id.empty()) s.Bind(1, camera_id);
  std::vector<std::pair<std::string, int64_t>> out;
  while (s.Step()) out.emplace_back(s.Text(0), s.Int(1));
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return out;
}

Result<std::vector<ModelVersion>> Store::ListModelVersions(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(camera_id));
  return SelectVersions(camera_id, "AND ?2 = ?2", 0);
}

}  // namespace luxpose::storage
