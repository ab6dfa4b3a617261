// The runs and samples tables. A run streamed in is a row with complete = 0 until its
// last batch is in.
#include "storage/run_table.h"

#include <set>

#include "common/clock.h"
#include "storage/columns.h"
#include "storage/copy_rows.h"

namespace luxpose::storage {
namespace {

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

// A sample as LoadTrainingSet reads it: kSampleColumns without run_id and row.
constexpr const char* kReadSampleColumns =
    "stop, measured_x_mm, measured_y_mm, measured_z_mm, lux, true_x_mm, true_y_mm, "
    "true_z_mm, frames, frames_used, frames_found, x_spread_mm, y_spread_mm, "
    "z_spread_mm, reprojection_px, ambiguity, frames_outliers";

Sample ReadSample(const Statement& s) {
  Sample x;
  if (!s.IsNull(0)) x.stop = static_cast<int32_t>(s.Int(0));
  x.measured = {s.Double(1), s.Double(2), s.Double(3), s.Double(4)};
  x.true_x_mm = s.Double(5);
  x.true_y_mm = s.Double(6);
  x.true_z_mm = s.Double(7);
  if (s.IsNull(8)) return x;
  x.detection = DetectionStats{static_cast<int32_t>(s.Int(8)),
                               static_cast<int32_t>(s.Int(9)),
                               static_cast<int32_t>(s.Int(10)),
                               s.Double(11),
                               s.Double(12),
                               s.Double(13),
                               s.Double(14),
                               s.Double(15)};
  if (!s.IsNull(16)) x.detection->frames_outliers = static_cast<int32_t>(s.Int(16));
  return x;
}

}  // namespace

Result<int64_t> RunTable::InsertRunRow(const std::string& camera_id, const RunMeta& meta,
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

Status RunTable::InsertSamples(int64_t run_id, int64_t first_row,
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

Result<std::optional<Run>> RunTable::FindByKey(const std::string& camera_id,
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

Result<Run> RunTable::CompleteRunRow(int64_t run_id, int64_t samples, const Span& span,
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

Result<Run> RunTable::Insert(const std::string& camera_id, const RunMeta& meta,
                             const std::vector<Sample>& samples) {
  if (samples.empty()) return InvalidArgument("a run needs at least one sample");
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto id, InsertRunRow(camera_id, meta, false));
  LUXPOSE_RETURN_IF_ERROR(InsertSamples(id, 0, samples));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto run, CompleteRunRow(id, static_cast<int64_t>(samples.size()), SpanOf(samples),
                               meta.idempotency_key));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return run;
}

Result<int64_t> RunTable::Begin(const std::string& camera_id, const RunMeta& meta) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto id, InsertRunRow(camera_id, meta, false));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return id;
}

Status RunTable::AppendSamples(int64_t run_id, int64_t first_row,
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

Result<Run> RunTable::Complete(int64_t run_id, int64_t samples, const Span& span,
                               const std::string& idempotency_key) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_ASSIGN_OR_RETURN(auto run,
                           CompleteRunRow(run_id, samples, span, idempotency_key));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return run;
}

Status RunTable::Abandon(int64_t run_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(auto del,
                           db_.Prepare("DELETE FROM runs WHERE id = ? AND complete = 0"));
  del.Bind(1, run_id);
  return del.Run();
}

Status RunTable::DeleteIncomplete() {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto any, db_.Prepare("SELECT EXISTS (SELECT 1 FROM runs WHERE complete = 0)"));
  if (!any.Step()) return db_.Error("look for incomplete runs");
  if (any.Int(0) == 0) return Status::Ok();  // nothing to do: write nothing
  return db_.Exec("DELETE FROM runs WHERE complete = 0");
}

Result<std::vector<Run>> RunTable::List(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare("SELECT " + kRun.List() +
                          " FROM runs WHERE camera_id = ? AND complete = 1 ORDER BY id"));
  s.Bind(1, camera_id);
  std::vector<Run> out;
  while (s.Step()) out.push_back(ReadRun(s));
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return out;
}

Result<int64_t> RunTable::Delete(const std::string& camera_id, int64_t run_id) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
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

Result<std::vector<int64_t>> RunTable::TrainingRunIds(
    const std::string& camera_id, const std::vector<int64_t>& run_ids) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto runs,
      db_.Prepare(
          "SELECT id FROM runs WHERE camera_id = ? AND complete = 1 ORDER BY id"));
  runs.Bind(1, camera_id);
  std::set<int64_t> owned;
  while (runs.Step()) owned.insert(runs.Int(0));
  LUXPOSE_RETURN_IF_ERROR(runs.status());
  if (run_ids.empty()) return std::vector<int64_t>(owned.begin(), owned.end());
  std::set<int64_t> wanted(run_ids.begin(), run_ids.end());
  for (int64_t id : wanted) {
    if (!owned.count(id)) {
      return NotFound("run " + std::to_string(id) + " is not a run of camera '" +
                      camera_id + "'");
    }
  }
  return std::vector<int64_t>(wanted.begin(), wanted.end());
}

Result<TrainingSet> RunTable::LoadTrainingSet(const std::string& camera_id,
                                              const std::vector<int64_t>& run_ids) {
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  TrainingSet set;
  LUXPOSE_ASSIGN_OR_RETURN(set.run_ids, TrainingRunIds(camera_id, run_ids));
  LUXPOSE_ASSIGN_OR_RETURN(auto s,
                           db_.Prepare(std::string("SELECT ") + kReadSampleColumns +
                                       " FROM samples WHERE run_id = ? ORDER BY row"));
  for (int64_t id : set.run_ids) {
    s.Reset();
    s.Bind(1, id);
    while (s.Step()) set.samples.push_back(ReadSample(s));
    LUXPOSE_RETURN_IF_ERROR(s.status());
  }
  return set;
}

Result<std::pair<int64_t, int64_t>> RunTable::CountRunsAndSamples() {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(auto s,
                           db_.Prepare("SELECT COUNT(*), COALESCE(SUM(sample_count), 0) "
                                       "FROM runs WHERE complete = 1"));
  if (!s.Step()) return db_.Error("count");
  return std::make_pair(s.Int(0), s.Int(1));
}

}  // namespace luxpose::storage
