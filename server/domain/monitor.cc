#include "server/domain/monitor.h"

#include "common/clock.h"
#include "server/domain/operator_hints.h"

namespace luxpose::server {
namespace {

VerifiedAnswer AnswerOf(const std::string& alias, const ModelVersion& model,
                        const Result<Correction>& c) {
  VerifiedAnswer a;
  a.alias = alias;
  a.version = model.version;
  a.answered = c.ok();
  if (!c.ok()) {
    a.refusal = WithOperatorHint(c.status()).message();
    a.refusal_reason = c.status().reason();
    return a;
  }
  a.x_mm = c->x_mm, a.y_mm = c->y_mm, a.z_mm = c->z_mm;
  a.has_interval = c->has_interval;
  a.z_lo_mm = c->z_lo_mm, a.z_hi_mm = c->z_hi_mm;
  a.extrapolated = c->extrapolated;
  return a;
}

// since_unix (seconds) as microseconds: INVALID_ARGUMENT when negative or past 9999.
Result<int64_t> SinceMicros(int64_t since_unix) {
  constexpr int64_t kYear10000 = 253'402'300'800;
  if (since_unix < 0 || since_unix >= kYear10000)
    return InvalidArgument(
        "since_unix is out of range; accepted: seconds since the Unix epoch, before the "
        "year 10000, or 0 for all");
  return since_unix * 1'000'000;
}

// A verification as a calibration sample: a stop of its own, the measured x or y as
// the truth where none was given.
Sample SampleOf(const Verification& v) {
  Sample s;
  s.measured = v.measured;
  s.true_x_mm = v.true_x_mm.value_or(v.measured.x_mm);
  s.true_y_mm = v.true_y_mm.value_or(v.measured.y_mm);
  s.true_z_mm = v.true_z_mm;
  return s;
}

// The camera's verifications since `since_us` (at most kMaxDriftVerifications), without
// those whose truth fails today's checks (stored by builds before them): no figure
// is made of a truth of 1e300 mm.
Result<std::vector<Verification>> SoundVerifications(storage::Store& store,
                                                     const std::string& camera_id,
                                                     int64_t since_us) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto all, store.verifications().List(camera_id, since_us, kMaxDriftVerifications));
  std::erase_if(all, [](const Verification& v) { return !CheckVerification(v).ok(); });
  return all;
}

// Verifications read into a run at a time.
constexpr size_t kVerificationPage = 10'000;

}  // namespace

Monitor::Monitor(storage::Store& store, VersionManager& versions,
                 ExtrinsicsManager& extrinsics, Cameras& cameras,
                 EngineObserver& observer)
    : store_(store),
      versions_(versions),
      extrinsics_(extrinsics),
      cameras_(cameras),
      observer_(observer) {}

Result<VerifyOutcome> Monitor::Verify(Verification v, bool allow_extrapolation,
                                      double confidence) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(v.camera_id));
  LUXPOSE_RETURN_IF_ERROR(CheckVerification(v));
  const auto live = versions_.AliasedModels(v.camera_id);
  if (live.empty()) {
    LUXPOSE_RETURN_IF_ERROR(store_.cameras().Get(v.camera_id).status());
    return Status(
        Code::kFailedPrecondition,
        "camera '" + v.camera_id + "' has no live version to verify; train one first",
        ErrorInfo{"NO_MODEL", {}});
  }
  if (v.measured_at_us == 0) v.measured_at_us = NowUnixMicros();
  VerifyOutcome out;
  out.extrinsics = extrinsics_.Of(v.camera_id);
  std::vector<double> promised;
  v.answers.clear();
  for (const auto& [alias, model] : live) {
    auto c = Correct(*model, v.measured, allow_extrapolation, confidence);
    v.answers.push_back(AnswerOf(alias, *model, c));
    out.corrections.push_back(c.ok() ? std::optional<Correction>(*c) : std::nullopt);
    promised.push_back(model->holdout.nested.mae_mm);
  }
  LUXPOSE_ASSIGN_OR_RETURN(v.id, store_.verifications().Insert(v));
  observer_.OnVerification(v, promised);
  out.stored = std::move(v);
  return out;
}

Result<DriftReport> Monitor::Drift(const std::string& camera_id, int64_t since_unix) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(const int64_t since_us, SinceMicros(since_unix));
  LUXPOSE_RETURN_IF_ERROR(store_.cameras().Get(camera_id).status());
  LUXPOSE_ASSIGN_OR_RETURN(auto verifications,
                           SoundVerifications(store_, camera_id, since_us));
  std::map<int64_t, ModelHandle> held;
  std::map<int64_t, const ModelVersion*> versions;
  for (const Verification& v : verifications) {
    for (const VerifiedAnswer& a : v.answers) {
      if (held.count(a.version)) continue;
      auto model = versions_.Load(camera_id, a.version);  // gone: no promise to judge
      held[a.version] = model.ok() ? *model : nullptr;
      if (model.ok()) versions[a.version] = model->get();
    }
  }
  return DriftReport{DriftOf(verifications, versions), verifications.size()};
}

Result<CompareReport> Monitor::Compare(const std::string& camera_id,
                                       const std::string& baseline_alias,
                                       const std::string& candidate_alias,
                                       int64_t since_unix) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_RETURN_IF_ERROR(ValidateId("alias", baseline_alias));
  LUXPOSE_RETURN_IF_ERROR(ValidateId("alias", candidate_alias));
  LUXPOSE_ASSIGN_OR_RETURN(const int64_t since_us, SinceMicros(since_unix));
  LUXPOSE_RETURN_IF_ERROR(store_.cameras().Get(camera_id).status());
  const auto live = versions_.AliasedModels(camera_id);
  for (const std::string* alias : {&baseline_alias, &candidate_alias}) {
    if (!live.count(*alias))
      return FailedPrecondition("alias '" + *alias + "' of camera '" + camera_id +
                                "' points at no version; set it with models activate "
                                "CAMERA VERSION --alias " +
                                *alias);
  }
  const ModelVersion& base = *live.at(baseline_alias);
  const ModelVersion& cand = *live.at(candidate_alias);
  LUXPOSE_ASSIGN_OR_RETURN(auto verifications,
                           SoundVerifications(store_, camera_id, since_us));
  return CompareReport{ComparePaired(verifications, base.version, cand.version),
                       baseline_alias, candidate_alias, base.holdout.nested.mae_mm,
                       cand.holdout.nested.mae_mm};
}

Result<UploadOutcome> Monitor::RunFromVerifications(const std::string& camera_id,
                                                    int64_t since_unix, RunMeta meta) {
  LUXPOSE_ASSIGN_OR_RETURN(int64_t since_us, SinceMicros(since_unix));
  LUXPOSE_ASSIGN_OR_RETURN(auto prior,
                           cameras_.PriorUpload(camera_id, meta.idempotency_key));
  if (prior) return *prior;
  if (meta.note.empty()) meta.note = "from verifications";
  meta.source_file = "verifications";
  // Skipping invalid rows: a verification stored by a build before today's checks may
  // hold a truth no sample may (it is counted as rejected, not copied).
  LUXPOSE_ASSIGN_OR_RETURN(auto upload, cameras_.BeginUpload(camera_id, meta, true));
  // Pages in (measured_at_us, id) order; a page starts at the last one's time, so the
  // ones already copied at that microsecond are skipped.
  std::pair<int64_t, int64_t> last{since_us, 0};
  for (;;) {
    LUXPOSE_ASSIGN_OR_RETURN(
        auto page, store_.verifications().List(camera_id, last.first, kVerificationPage));
    size_t fresh = 0;
    for (const Verification& v : page) {
      if (std::pair{v.measured_at_us, v.id} <= last) continue;
      LUXPOSE_RETURN_IF_ERROR(upload->Add(SampleOf(v)));
      last = {v.measured_at_us, v.id}, ++fresh;
    }
    if (page.size() < kVerificationPage) break;
    if (fresh == 0)
      return ResourceExhausted("more than " + std::to_string(kVerificationPage) +
                               " verifications share one microsecond; nothing stored");
  }
  if (upload->rows() == 0)
    return FailedPrecondition("camera '" + camera_id +
                              "' has no verifications since then to copy into a run");
  return upload->Finish();
}

}  // namespace luxpose::server
