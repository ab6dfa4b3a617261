// VerificationTable: measurements whose true position is known, each with what every
// live version answered. Versions are kept by number: a deleted version keeps the
// record of what it answered.
//
// Thread-safe: every call takes the store's one connection in turn (SharedDatabase);
// each write is one transaction. Handed out by Store::verifications().
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "model/verification.h"
#include "storage/shared_database.h"

namespace luxpose::storage {

class VerificationTable {
 public:
  explicit VerificationTable(SharedDatabase& shared) : mu_(shared.mu), db_(shared.db) {}
  VerificationTable(const VerificationTable&) = delete;
  VerificationTable& operator=(const VerificationTable&) = delete;

  // Stores one with its answers, received now (sets received_at_unix), and returns its
  // id; NOT_FOUND for an unknown camera.
  Result<int64_t> Insert(const Verification& v);
  // The camera's verifications measured at or after `since_us`, oldest first, with
  // their answers: at most `limit`, the oldest ones (the latest ones with `latest`).
  Result<std::vector<Verification>> List(const std::string& camera_id, int64_t since_us,
                                         size_t limit, bool latest = false);

 private:
  // Pieces of Insert; called with mu_ held, inside its transaction.
  Result<int64_t> InsertRow(const Verification& v);
  Status InsertAnswers(int64_t id, const Verification& v);
  // Adds to `out` (ordered by id within its span) the answers of its verifications.
  Status ReadAnswers(const std::string& camera_id, std::vector<Verification>& out);

  std::mutex& mu_;
  Database& db_;
};

}  // namespace luxpose::storage
