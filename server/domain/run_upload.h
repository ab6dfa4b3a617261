// RunUpload: a calibration run stored as it streams in.
//
// Samples are checked as they arrive; valid ones are handed, a batch at a time, to a
// writer thread that appends them to an invisible run in the store while the next
// batch arrives. Finish makes the run visible in one durable commit, or deletes it and
// says why; so does destroying an upload that was never finished (a cancelled or
// failed call). Memory stays at a few batches whatever the size of the run.
//
// One caller thread per upload (the writer is internal).
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "answers/answers.h"
#include "common/status.h"
#include "model/regression.h"
#include "model/sample.h"
#include "model/scale_check.h"
#include "storage/store.h"

namespace luxpose::server {

// The most samples a run may hold unless the server is told otherwise
// (--max-samples-per-run): the one place this default is written.
inline constexpr size_t kDefaultMaxSamplesPerRun = 10'000'000;

// What an upload may hold and tell, and whom it tells once its run is stored.
struct UploadPolicy {
  // A run with more samples is refused with RESOURCE_EXHAUSTED.
  size_t max_samples = kDefaultMaxSamplesPerRun;
  // How many offending samples a rejected upload lists.
  size_t max_listed_errors = 20;
  bool skip_invalid = false;
  // What the camera was registered with, to check the scale of stops measured from
  // frames (none: not checked).
  std::optional<RegisteredScale> scale;
  // Called once the run is stored (may be empty).
  std::function<void(const UploadOutcome&)> on_stored;
};

// What an upload answers when its idempotency key names a run already stored.
UploadOutcome ReplayOf(const Run& prior);

class RunUpload {
 public:
  // Samples handed to the writer at a time.
  static constexpr size_t kBatch = 4096;
  // Batches waiting for the writer before Add waits too.
  static constexpr size_t kQueued = 4;

  RunUpload(storage::Store& store, std::string camera_id, RunMeta meta,
            UploadPolicy policy);
  ~RunUpload();
  RunUpload(const RunUpload&) = delete;
  RunUpload& operator=(const RunUpload&) = delete;

  // The next sample of the upload; `problem` when the server already found it invalid
  // (a stop whose frames had no marker); `source`, where the client says it came from
  // (shown as it is: bounded by the caller). RESOURCE_EXHAUSTED past the server's
  // maximum per run; the store's error when writing failed.
  Status Add(Sample sample, std::optional<FieldError> problem = std::nullopt,
             std::string source = {});
  // Commits the run, or deletes it: INVALID_ARGUMENT when samples were invalid (unless
  // skip_invalid) or none was valid.
  Result<UploadOutcome> Finish();
  // The INVALID_ARGUMENT that Finish would answer for the invalid samples seen so far
  // (none with skip_invalid), or OK.
  Status Rejection() const;
  // Samples added so far, valid or not.
  size_t rows() const { return rows_; }

 private:
  // The outcome of an upload whose key a concurrent upload committed first.
  Result<UploadOutcome> Replayed();
  std::vector<Sample> DetectedSamples() const;
  void Hand(std::vector<Sample> batch);
  void WriterLoop();
  // Stops the writer and waits for it; the writer's status.
  Status StopWriter();
  void Abandon();

  storage::Store& store_;
  const std::string camera_id_;
  const RunMeta meta_;
  const UploadPolicy policy_;

  size_t rows_ = 0;  // samples seen
  UploadOutcome out_;
  Span span_ = Span::Empty();
  std::vector<Sample> batch_;  // valid samples not yet handed to the writer
  bool handed_any_ = false;
  bool finished_ = false;

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::vector<Sample>> queue_;
  bool closing_ = false;
  Status writer_status_;
  std::optional<int64_t> run_id_;  // set once the writer began the run
  int64_t written_ = 0;
  std::thread writer_;
};

}  // namespace luxpose::server
