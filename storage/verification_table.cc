// The verifications and verification_answers tables: one row per verification, one per
// live version's answer.
#include "storage/verification_table.h"

#include <algorithm>
#include <map>

#include "common/clock.h"
#include "storage/copy_rows.h"

namespace luxpose::storage {
namespace {

constexpr const char* kVerificationColumns =
    "id, camera_id, measured_at_us, received_at, measured_x_mm, measured_y_mm, "
    "measured_z_mm, lux, true_x_mm, true_y_mm, true_z_mm";

std::optional<double> OptionalDouble(const Statement& s, int column) {
  return s.IsNull(column) ? std::nullopt : std::optional<double>(s.Double(column));
}

Verification ReadVerification(const Statement& s) {
  Verification v;
  v.id = s.Int(0);
  v.camera_id = s.Text(1);
  v.measured_at_us = s.Int(2);
  v.received_at_unix = s.Int(3);
  v.measured = {s.Double(4), s.Double(5), s.Double(6), s.Double(7)};
  v.true_x_mm = OptionalDouble(s, 8);
  v.true_y_mm = OptionalDouble(s, 9);
  v.true_z_mm = s.Double(10);
  return v;
}

VerifiedAnswer ReadAnswer(const Statement& s) {
  VerifiedAnswer a;
  a.alias = s.Text(1);
  a.version = s.Int(2);
  a.answered = s.IsNull(3);
  if (!a.answered) a.refusal = s.Text(3);
  a.x_mm = s.IsNull(4) ? 0 : s.Double(4);
  a.y_mm = s.IsNull(5) ? 0 : s.Double(5);
  a.z_mm = s.IsNull(6) ? 0 : s.Double(6);
  a.has_interval = !s.IsNull(7) && !s.IsNull(8);
  if (a.has_interval) a.z_lo_mm = s.Double(7), a.z_hi_mm = s.Double(8);
  a.extrapolated = s.Int(9) != 0;
  return a;
}

constexpr const char* kAnswerColumns =
    "verification_id, alias, version, refusal, x_mm, y_mm, z_mm, z_lo_mm, z_hi_mm, "
    "extrapolated";

// The answers as COPY rows, in kAnswerColumns' order.
CopyRows AnswerRows(int64_t verification_id, const Verification& v) {
  CopyRows rows;
  for (const VerifiedAnswer& a : v.answers) {
    rows.Int(verification_id).Text(a.alias).Int(a.version);
    if (a.answered) {
      rows.Null().Double(a.x_mm).Double(a.y_mm).Double(a.z_mm);
    } else {
      rows.Text(a.refusal).Null().Null().Null();
    }
    if (a.answered && a.has_interval) {
      rows.Double(a.z_lo_mm).Double(a.z_hi_mm);
    } else {
      rows.Null().Null();
    }
    rows.Int(int64_t{a.extrapolated ? 1 : 0}).EndRow();
  }
  return rows;
}

}  // namespace

Result<int64_t> VerificationTable::InsertRow(const Verification& v) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto ins, db_.Prepare("INSERT INTO verifications (camera_id, measured_at_us, "
                            "received_at, measured_x_mm, measured_y_mm, measured_z_mm, "
                            "lux, true_x_mm, true_y_mm, true_z_mm) VALUES (?, ?, ?, ?, "
                            "?, ?, ?, ?, ?, ?) RETURNING id"));
  ins.Bind(1, v.camera_id).Bind(2, v.measured_at_us).Bind(3, NowUnix());
  ins.Bind(4, v.measured.x_mm).Bind(5, v.measured.y_mm).Bind(6, v.measured.z_mm);
  ins.Bind(7, v.measured.lux).Bind(8, v.true_x_mm).Bind(9, v.true_y_mm);
  ins.Bind(10, v.true_z_mm);
  if (!ins.Step()) {
    LUXPOSE_RETURN_IF_ERROR(ins.status());
    return db_.Error("insert verification");
  }
  const int64_t id = ins.Int(0);
  LUXPOSE_RETURN_IF_ERROR(ins.Run());  // finish the statement
  return id;
}

Status VerificationTable::InsertAnswers(int64_t id, const Verification& v) {
  // PostgreSQL: one COPY instead of a round trip per answer.
  if (db_.dialect() == Dialect::kPostgres)
    return db_.CopyIn("verification_answers", kAnswerColumns, AnswerRows(id, v).Take());
  LUXPOSE_ASSIGN_OR_RETURN(
      auto row, db_.Prepare(std::string("INSERT INTO verification_answers (") +
                            kAnswerColumns + ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
  for (const VerifiedAnswer& a : v.answers) {
    row.Reset();
    row.Bind(1, id).Bind(2, a.alias).Bind(3, a.version);
    if (a.answered) {
      row.BindNull(4).Bind(5, a.x_mm).Bind(6, a.y_mm).Bind(7, a.z_mm);
    } else {
      row.Bind(4, a.refusal).BindNull(5).BindNull(6).BindNull(7);
    }
    if (a.answered && a.has_interval) {
      row.Bind(8, a.z_lo_mm).Bind(9, a.z_hi_mm);
    } else {
      row.BindNull(8).BindNull(9);
    }
    row.Bind(10, int64_t{a.extrapolated ? 1 : 0});
    LUXPOSE_RETURN_IF_ERROR(row.Run());
  }
  return Status::Ok();
}

Result<int64_t> VerificationTable::Insert(const Verification& v) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  // No row lock: verifications of one camera need not take turns.
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, v.camera_id, CameraLock::kNone));
  LUXPOSE_ASSIGN_OR_RETURN(const int64_t id, InsertRow(v));
  LUXPOSE_RETURN_IF_ERROR(InsertAnswers(id, v));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return id;
}

Status VerificationTable::ReadAnswers(const std::string& camera_id,
                                      std::vector<Verification>& out) {
  std::map<int64_t, size_t> index;
  for (size_t i = 0; i < out.size(); ++i) index[out[i].id] = i;
  LUXPOSE_ASSIGN_OR_RETURN(
      auto a, db_.Prepare("SELECT a.verification_id, a.alias, a.version, a.refusal, "
                          "a.x_mm, a.y_mm, a.z_mm, a.z_lo_mm, a.z_hi_mm, a.extrapolated "
                          "FROM verification_answers a JOIN verifications v ON v.id = "
                          "a.verification_id WHERE v.camera_id = ? AND v.id BETWEEN ? "
                          "AND ? ORDER BY a.verification_id, a.alias"));
  a.Bind(1, camera_id).Bind(2, index.begin()->first).Bind(3, index.rbegin()->first);
  while (a.Step()) {
    auto it = index.find(a.Int(0));
    if (it != index.end()) out[it->second].answers.push_back(ReadAnswer(a));
  }
  return a.status();
}

Result<std::vector<Verification>> VerificationTable::List(const std::string& camera_id,
                                                          int64_t since_us, size_t limit,
                                                          bool latest) {
  // Answers are written with their verification, in one transaction: whichever
  // verifications the first query sees, the second finds all their answers.
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s,
      db_.Prepare(std::string("SELECT ") + kVerificationColumns +
                  " FROM verifications WHERE camera_id = ? AND measured_at_us "
                  ">= ? ORDER BY " +
                  (latest ? "measured_at_us DESC, id DESC" : "measured_at_us, id") +
                  " LIMIT ?"));
  s.Bind(1, camera_id).Bind(2, since_us).Bind(3, static_cast<int64_t>(limit));
  std::vector<Verification> out;
  while (s.Step()) out.push_back(ReadVerification(s));
  LUXPOSE_RETURN_IF_ERROR(s.status());
  if (out.empty()) return out;
  if (latest) std::reverse(out.begin(), out.end());
  LUXPOSE_RETURN_IF_ERROR(ReadAnswers(camera_id, out));
  return out;
}

}  // namespace luxpose::storage
