// The camera_extrinsics table: one row per change (a set or a clear); the camera's
// extrinsics in force are its latest row not rolled back.
#include "storage/extrinsics_table.h"

#include <cstdio>
#include <cstdlib>

#include "common/clock.h"

namespace luxpose::storage {
namespace {

constexpr const char* kExtrinsicsColumns =
    "id, camera_id, cleared, r00, r01, r02, r10, r11, r12, r20, r21, r22, tx_mm, ty_mm, "
    "tz_mm, scale, source, pairs, rms_mm, max_residual_mm, set_by, set_at, rolled_back, "
    "residuals_mm";

// Residuals as stored: comma-separated, each to round-trip.
std::string JoinResiduals(const std::vector<double>& r) {
  std::string out;
  char buf[32];
  for (double v : r) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    if (!out.empty()) out += ',';
    out += buf;
  }
  return out;
}

std::vector<double> SplitResiduals(const std::string& text) {
  std::vector<double> out;
  const char* p = text.c_str();
  while (*p) {
    char* end = nullptr;
    out.push_back(std::strtod(p, &end));
    if (end == p) break;
    p = *end == ',' ? end + 1 : end;
  }
  return out;
}

ExtrinsicsChange ReadChange(const Statement& s) {
  ExtrinsicsChange c;
  c.id = s.Int(0);
  c.cleared = s.Int(2) != 0;
  c.rolled_back = s.Int(22) != 0;
  Extrinsics& e = c.extrinsics;
  e.id = c.id;
  if (!c.cleared) {
    for (int k = 0; k < 9; ++k) e.transform.rotation(k / 3, k % 3) = s.Double(3 + k);
    e.transform.translation_mm = {s.Double(12), s.Double(13), s.Double(14)};
    e.transform.scale = s.Double(15);
    e.rms_mm = s.IsNull(18) ? 0 : s.Double(18);
    e.max_residual_mm = s.IsNull(19) ? 0 : s.Double(19);
    if (!s.IsNull(23)) e.residuals_mm = SplitResiduals(s.Text(23));
  }
  e.source = s.Text(16);
  e.pairs = s.Int(17);
  e.set_by = s.Text(20);
  e.set_at_unix = s.Int(21);
  return c;
}

}  // namespace

Result<std::optional<Extrinsics>> ExtrinsicsTable::CurrentLocked(
    const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s,
      db_.Prepare(std::string("SELECT ") + kExtrinsicsColumns +
                  " FROM camera_extrinsics WHERE camera_id = ? AND rolled_back = 0 "
                  "ORDER BY id DESC LIMIT 1"));
  s.Bind(1, camera_id);
  if (!s.Step()) {
    LUXPOSE_RETURN_IF_ERROR(s.status());
    return std::optional<Extrinsics>();
  }
  ExtrinsicsChange c = ReadChange(s);
  return c.cleared ? std::nullopt : std::optional<Extrinsics>(c.extrinsics);
}

Result<int64_t> ExtrinsicsTable::InsertChange(const std::string& camera_id,
                                              const std::optional<Extrinsics>& e,
                                              const std::string& set_by, int64_t now) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto ins,
      db_.Prepare(
          "INSERT INTO camera_extrinsics (camera_id, cleared, r00, r01, r02, r10, "
          "r11, r12, r20, r21, r22, tx_mm, ty_mm, tz_mm, scale, source, pairs, "
          "rms_mm, max_residual_mm, set_by, set_at, residuals_mm) VALUES (?, ?, ?, "
          "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING id"));
  ins.Bind(1, camera_id).Bind(2, int64_t{e ? 0 : 1});
  for (int k = 0; k < 13; ++k) ins.BindNull(3 + k);
  if (e) {
    const RigidTransform& t = e->transform;
    for (int k = 0; k < 9; ++k) ins.Bind(3 + k, t.rotation(k / 3, k % 3));
    for (int k = 0; k < 3; ++k) ins.Bind(12 + k, t.translation_mm(k));
    ins.Bind(15, t.scale);
  }
  ins.Bind(16, e ? e->source : std::string("clear")).Bind(17, e ? e->pairs : 0);
  ins.Bind(18, e ? std::optional<double>(e->rms_mm) : std::nullopt);
  ins.Bind(19, e ? std::optional<double>(e->max_residual_mm) : std::nullopt);
  ins.Bind(20, set_by).Bind(21, now);
  if (e && !e->residuals_mm.empty()) {
    ins.Bind(22, JoinResiduals(e->residuals_mm));
  } else {
    ins.BindNull(22);
  }
  if (!ins.Step()) {
    LUXPOSE_RETURN_IF_ERROR(ins.status());
    return db_.Error("insert extrinsics");
  }
  const int64_t id = ins.Int(0);
  LUXPOSE_RETURN_IF_ERROR(ins.Run());  // finish the statement
  return id;
}

Result<std::optional<Extrinsics>> ExtrinsicsTable::Set(const std::string& camera_id,
                                                       const std::optional<Extrinsics>& e,
                                                       const std::string& set_by) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  const int64_t now = NowUnix();
  LUXPOSE_ASSIGN_OR_RETURN(const int64_t id, InsertChange(camera_id, e, set_by, now));
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(db_, camera_id));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  if (!e) return std::optional<Extrinsics>();
  Extrinsics stored = *e;
  stored.id = id, stored.set_by = set_by, stored.set_at_unix = now;
  return std::optional<Extrinsics>(stored);
}

Result<std::optional<Extrinsics>> ExtrinsicsTable::Rollback(
    const std::string& camera_id) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto latest, db_.Prepare("SELECT id FROM camera_extrinsics WHERE camera_id = ? AND "
                               "rolled_back = 0 ORDER BY id DESC LIMIT 1"));
  latest.Bind(1, camera_id);
  if (!latest.Step()) {
    LUXPOSE_RETURN_IF_ERROR(latest.status());
    return FailedPrecondition("camera '" + camera_id +
                              "' has no extrinsics change left to roll back");
  }
  const int64_t id = latest.Int(0);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto mark,
      db_.Prepare("UPDATE camera_extrinsics SET rolled_back = 1 WHERE id = ?"));
  mark.Bind(1, id);
  LUXPOSE_RETURN_IF_ERROR(mark.Run());
  LUXPOSE_ASSIGN_OR_RETURN(auto now, CurrentLocked(camera_id));
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(db_, camera_id));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return now;
}

Result<std::optional<Extrinsics>> ExtrinsicsTable::Current(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  return CurrentLocked(camera_id);
}

Result<std::vector<std::pair<std::string, Extrinsics>>> ExtrinsicsTable::AllCurrent() {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare(std::string("SELECT ") + kExtrinsicsColumns +
                          " FROM camera_extrinsics e WHERE rolled_back = 0 AND id = "
                          "(SELECT MAX(id) FROM camera_extrinsics WHERE camera_id = "
                          "e.camera_id AND rolled_back = 0) ORDER BY camera_id"));
  std::vector<std::pair<std::string, Extrinsics>> out;
  while (s.Step()) {
    ExtrinsicsChange c = ReadChange(s);
    if (!c.cleared) out.emplace_back(s.Text(1), c.extrinsics);
  }
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return out;
}

Result<std::vector<ExtrinsicsChange>> ExtrinsicsTable::History(
    const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare(std::string("SELECT ") + kExtrinsicsColumns +
                          " FROM camera_extrinsics WHERE camera_id = ? ORDER BY id"));
  s.Bind(1, camera_id);
  std::vector<ExtrinsicsChange> out;
  while (s.Step()) out.push_back(ReadChange(s));
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return out;
}

}  // namespace luxpose::storage
