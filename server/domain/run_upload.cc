#include "server/domain/run_upload.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>

namespace luxpose::server {

RunUpload::RunUpload(storage::Store& store, std::string camera_id, RunMeta meta,
                     UploadPolicy policy)
    : store_(store),
      camera_id_(std::move(camera_id)),
      meta_(std::move(meta)),
      policy_(std::move(policy)) {
  batch_.reserve(kBatch);
}

RunUpload::~RunUpload() {
  if (!finished_) Abandon();
}

Status RunUpload::Add(Sample sample, std::optional<FieldError> problem,
                      std::string source) {
  if (rows_ >= policy_.max_samples) {
    return ResourceExhausted("run has more than " + std::to_string(policy_.max_samples) +
                             " samples, the server's maximum per run; nothing stored");
  }
  ++rows_;
  if (!problem) problem = CheckSample(sample);
  if (problem) {
    ++out_.rejected;
    if (out_.problems.size() < policy_.max_listed_errors)
      out_.problems.push_back({rows_, *problem, std::move(source)});
    return Status::Ok();
  }
  if (out_.rejected > 0 && !policy_.skip_invalid)
    return Status::Ok();  // rejected at Finish
  ++out_.accepted;
  const Measurement& m = sample.measured;
  span_.Add(m);
  if (sample.detection) out_.detected.push_back({rows_, sample, std::move(source)});
  batch_.push_back(std::move(sample));
  if (batch_.size() >= kBatch) {
    std::vector<Sample> full;
    full.reserve(kBatch);
    full.swap(batch_);
    Hand(std::move(full));
    std::lock_guard lock(mu_);
    if (!writer_status_.ok()) return writer_status_;
  }
  return Status::Ok();
}

void RunUpload::Hand(std::vector<Sample> batch) {
  if (!handed_any_) {
    handed_any_ = true;
    writer_ = std::thread([this] { WriterLoop(); });
  }
  std::unique_lock lock(mu_);
  cv_.wait(lock, [&] { return queue_.size() < kQueued || !writer_status_.ok(); });
  if (!writer_status_.ok()) return;  // the run is failing: drop the batch
  queue_.push_back(std::move(batch));
  cv_.notify_all();
}

void RunUpload::WriterLoop() {
  for (;;) {
    std::vector<Sample> batch;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return !queue_.empty() || closing_; });
      if (queue_.empty()) return;  // closing, and all written
      batch = std::move(queue_.front());
      queue_.pop_front();
      cv_.notify_all();
    }
    Status s;
    if (!run_id_) {
      auto id = store_.runs().Begin(camera_id_, meta_);
      if (id.ok()) {
        std::lock_guard lock(mu_);
        run_id_ = *id;
      } else {
        s = id.status();
      }
    }
    if (s.ok()) s = store_.runs().AppendSamples(*run_id_, written_, batch);
    std::lock_guard lock(mu_);
    if (!s.ok()) {
      writer_status_ = s;
      queue_.clear();
      cv_.notify_all();
      return;
    }
    written_ += static_cast<int64_t>(batch.size());
  }
}

Status RunUpload::StopWriter() {
  {
    std::lock_guard lock(mu_);
    closing_ = true;
    cv_.notify_all();
  }
  if (writer_.joinable()) writer_.join();
  std::lock_guard lock(mu_);
  return writer_status_;
}

void RunUpload::Abandon() {
  finished_ = true;
  {
    std::lock_guard lock(mu_);
    queue_.clear();  // nothing more is worth writing
  }
  (void)StopWriter();
  if (run_id_) {
    if (Status s = store_.runs().Abandon(*run_id_); !s.ok())
      spdlog::warn(
          "camera {}: cannot delete the unfinished run {}: {} (deleted on restart)",
          camera_id_, *run_id_, s.ToString());
  }
}

namespace {

// Each distinct reason of `problems` once, at its first sample, with how many of the
// listed ones share it: "sample 0 (a.png) frames: frame is 1280x720 ... (85 samples)".
std::string DistinctReasons(const std::vector<SampleProblem>& problems, size_t most) {
  std::vector<std::pair<const SampleProblem*, size_t>> distinct;
  for (const SampleProblem& p : problems) {
    auto same = std::find_if(distinct.begin(), distinct.end(), [&](const auto& d) {
      return d.first->error.field == p.error.field &&
             d.first->error.reason == p.error.reason;
    });
    if (same != distinct.end()) {
      ++same->second;
    } else {
      distinct.push_back({&p, 1});
    }
  }
  std::string out;
  for (size_t i = 0; i < distinct.size() && i < most; ++i) {
    const auto& [p, n] = distinct[i];
    out += "; " + SampleLabel(p->row, p->source) + " " + p->error.field + ": " +
           p->error.reason;
    if (n > 1) out += " (" + std::to_string(n) + " samples)";
  }
  if (distinct.size() > most) out += "; ...";
  return out;
}

}  // namespace

Status RunUpload::Rejection() const {
  if (out_.rejected == 0 || policy_.skip_invalid) return Status::Ok();
  std::string msg = "run rejected, nothing stored: " + std::to_string(out_.rejected) +
                    " of " + std::to_string(rows_) + " samples are invalid" +
                    DistinctReasons(out_.problems, 5);
  // Dropping every sample would store nothing: then the cause must be fixed instead.
  if (out_.rejected < rows_) msg += " (upload with skip_invalid to drop invalid samples)";
  return InvalidArgument(msg, ErrorInfo{"INVALID_SAMPLES",
                                        {{"value", std::to_string(out_.rejected)},
                                         {"samples", std::to_string(rows_)}}});
}

Result<UploadOutcome> RunUpload::Finish() {
  if (Status rejected = Rejection(); !rejected.ok()) {
    Abandon();
    return rejected;
  }
  if (out_.accepted == 0) {
    Abandon();
    return InvalidArgument(rows_ == 0 ? "run has no samples; accepted: at least one"
                                      : "run has no valid samples; nothing stored");
  }
  auto commit = [&]() -> Result<Run> {
    if (!handed_any_) {
      finished_ = true;  // a small run: one transaction, nothing left behind on failure
      return store_.runs().Insert(camera_id_, meta_, batch_);
    }
    if (!batch_.empty()) Hand(std::move(batch_));
    Status written = StopWriter();
    if (!written.ok()) {
      Abandon();
      return written;
    }
    auto run = store_.runs().Complete(*run_id_, static_cast<int64_t>(out_.accepted),
                                      span_, meta_.idempotency_key);
    if (!run.ok()) {
      Abandon();
      return run.status();
    }
    finished_ = true;
    return run;
  };
  auto run = commit();
  if (run.status().code() == Code::kAlreadyExists) return Replayed();
  if (!run.ok()) return run.status();
  out_.run = std::move(*run);
  if (policy_.scale) out_.warnings = ScaleWarnings(DetectedSamples(), *policy_.scale);
  if (policy_.on_stored) policy_.on_stored(out_);
  return std::move(out_);
}

std::vector<Sample> RunUpload::DetectedSamples() const {
  std::vector<Sample> out;
  out.reserve(out_.detected.size());
  for (const DetectedStop& d : out_.detected) out.push_back(d.sample);
  return out;
}

Result<UploadOutcome> RunUpload::Replayed() {
  LUXPOSE_ASSIGN_OR_RETURN(auto prior,
                           store_.runs().FindByKey(camera_id_, meta_.idempotency_key));
  if (!prior)
    return Aborted("the run stored with this idempotency_key is gone; send again");
  return ReplayOf(*prior);
}

UploadOutcome ReplayOf(const Run& prior) {
  UploadOutcome out;
  out.run = prior;
  out.accepted = static_cast<size_t>(prior.samples);
  out.replayed = true;
  return out;
}

}  // namespace luxpose::server
