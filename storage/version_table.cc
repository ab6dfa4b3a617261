// The model_versions, range_models, version_figures, aliases and alias_moves tables:
// each version's row, its range models and figures, and the aliases that point at
// versions. With version_details.cc, the one codec of a version's stored form.
#include "storage/version_table.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "common/clock.h"
#include "common/text.h"
#include "model/regression.h"
#include "model/version_checks.h"
#include "storage/columns.h"
#include "storage/store_rows.h"
#include "storage/version_details.h"

namespace luxpose::storage {
namespace {

// An R² stored as NULL (undefined, by builds before it read 0 there) reads as 0.
double StoredR2(const Statement& s, int column) {
  return s.IsNull(column) ? 0.0 : s.Double(column);
}

std::optional<double> Finite(double v) {
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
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

Result<int64_t> VersionTable::NextVersionNumber(const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto bump, db_.Prepare("UPDATE cameras SET last_version = last_version + 1 "
                             "WHERE id = ? RETURNING last_version"));
  bump.Bind(1, camera_id);
  if (!bump.Step()) return db_.Error("version number");
  int64_t version = bump.Int(0);
  LUXPOSE_RETURN_IF_ERROR(bump.Run());
  return version;
}

Status VersionTable::InsertVersionRow(const ModelVersion& model, int64_t version) {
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

Status VersionTable::InsertRangeModels(const ModelVersion& model, int64_t version) {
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

Status VersionTable::InsertFigures(const ModelVersion& model, int64_t version) {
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

Result<bool> VersionTable::HasProduction(const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto prod, db_.Prepare("SELECT 1 FROM aliases WHERE camera_id = ? AND name = ?"));
  prod.Bind(1, camera_id).Bind(2, std::string(kProductionAlias));
  const bool found = prod.Step();
  LUXPOSE_RETURN_IF_ERROR(prod.status());
  return found;
}

Result<int64_t> VersionTable::Insert(const ModelVersion& model, bool activate,
                                     std::optional<AliasMove>* production_moved) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, model.camera_id));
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
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(db_, model.camera_id));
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

Result<std::vector<ModelVersion>> VersionTable::SelectVersions(
    const std::string& camera_id, const std::string& where, int64_t arg) {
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

Status VersionTable::RequireVersion(const std::string& camera_id, int64_t version) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s,
      db_.Prepare("SELECT 1 FROM model_versions WHERE camera_id = ? AND version = ?"));
  s.Bind(1, camera_id).Bind(2, version);
  if (s.Step()) return Status::Ok();
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return NotFound(
      "camera '" + camera_id + "' has no model version " + std::to_string(version),
      ErrorInfo{"VERSION_NOT_FOUND", {{"version", std::to_string(version)}}});
}

Result<AliasMove> VersionTable::SetAliasLocked(const std::string& camera_id,
                                               const std::string& alias,
                                               int64_t version) {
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

Result<AliasMove> VersionTable::MoveAlias(const std::string& camera_id,
                                          const std::string& alias, int64_t version) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  LUXPOSE_RETURN_IF_ERROR(RequireVersion(camera_id, version));
  LUXPOSE_ASSIGN_OR_RETURN(auto move, SetAliasLocked(camera_id, alias, version));
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(db_, camera_id));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return move;
}

Result<AliasMove> VersionTable::RollbackAlias(const std::string& camera_id,
                                              const std::string& alias) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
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
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(db_, camera_id));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return AliasMove{camera_id, alias, live[1].second, live[0].second};
}

Result<std::vector<AliasMove>> VersionTable::ListAliases(const std::string& camera_id) {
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

Result<std::string> VersionTable::AliasesAt(const std::string& camera_id,
                                            int64_t version) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto pointing,
      db_.Prepare(
          "SELECT name FROM aliases WHERE camera_id = ? AND version = ? ORDER BY name"));
  pointing.Bind(1, camera_id).Bind(2, version);
  std::string names;
  while (pointing.Step()) names += (names.empty() ? "" : ", ") + pointing.Text(0);
  LUXPOSE_RETURN_IF_ERROR(pointing.status());
  return names;
}

Status VersionTable::Delete(const std::string& camera_id, int64_t version) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  LUXPOSE_RETURN_IF_ERROR(RequireVersion(camera_id, version));
  LUXPOSE_ASSIGN_OR_RETURN(std::string names, AliasesAt(camera_id, version));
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
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(db_, camera_id));
  return txn.Commit();
}

Result<ModelVersion> VersionTable::Get(const std::string& camera_id, int64_t version) {
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto found,
                           SelectVersions(camera_id, "AND version = ?2", version));
  if (found.empty()) {
    return NotFound(
        "camera '" + camera_id + "' has no model version " + std::to_string(version),
        ErrorInfo{"VERSION_NOT_FOUND", {{"version", std::to_string(version)}}});
  }
  return std::move(found.front());
}

Result<std::vector<std::pair<std::string, int64_t>>> VersionTable::ListNumbers(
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

Result<std::vector<ModelVersion>> VersionTable::List(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  return SelectVersions(camera_id, "AND ?2 = ?2", 0);
}
}  // namespace luxpose::storage
