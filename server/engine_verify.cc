// The Engine's verifications: live answers of every aliased version to measurements of
// known truth, stored; and the drift they reveal.
#include <chrono>

#include "server/engine.h"

namespace luxpose::server {
namespace {

int64_t NowMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

VerifiedAnswer AnswerOf(const std::string& alias, const ModelVersion& model,
                        const Result<Correction>& c) {
  VerifiedAnswer a;
  a.alias = alias;
  a.version = model.version;
  a.answered = c.ok();
  if (!c.ok()) {
    a.refusal = c.status().message();
    return a;
  }
  a.x_mm = c->x_mm, a.y_mm = c->y_mm, a.z_mm = c->z_mm;
  a.has_interval = c->has_interval;
  a.z_lo_mm = c->z_lo_mm, a.z_hi_mm = c->z_hi_mm;
  a.extrapolated = c->extrapolated;
  return a;
}

}  // namespace

Result<VerifyOutcome> Engine::Verify(Verification v, bool allow_extrapolation,
                                     double confidence) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", v.camera_id));
  LUXPOSE_RETURN_IF_ERROR(CheckVerification(v));
  if (v.measured_at_us < 0)
    return InvalidArgument(
        "timestamp_us is negative; accepted: microseconds since the "
        "Unix epoch, or 0 for now");
  const auto live = versions_.AliasedModels(v.camera_id);
  if (live.empty()) {
    LUXPOSE_RETURN_IF_ERROR(store_->GetCamera(v.camera_id).status());
    return FailedPrecondition("camera '" + v.camera_id +
                              "' has no live version to verify; train one first");
  }
  if (v.measured_at_us == 0) v.measured_at_us = NowMicros();
  VerifyOutcome out;
  std::vector<double> promised;
  v.answers.clear();
  for (const auto& [alias, model] : live) {
    auto c = Correct(*model, v.measured, allow_extrapolation, confidence);
    v.answers.push_back(AnswerOf(alias, *model, c));
    out.corrections.push_back(c.ok() ? std::optional<Correction>(*c) : std::nullopt);
    promised.push_back(model->holdout.nested.mae_mm);
  }
  LUXPOSE_ASSIGN_OR_RETURN(v.id, store_->InsertVerification(v));
  observer_->OnVerification(v, promised);
  out.stored = std::move(v);
  return out;
}

Result<DriftReport> Engine::Drift(const std::string& camera_id, int64_t since_unix) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  if (since_unix < 0)
    return InvalidArgument("since is negative; accepted: seconds since the Unix epoch");
  LUXPOSE_RETURN_IF_ERROR(store_->GetCamera(camera_id).status());
  LUXPOSE_ASSIGN_OR_RETURN(auto verifications,
                           store_->ListVerifications(camera_id, since_unix * 1'000'000,
                                                     kMaxDriftVerifications));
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

}  // namespace luxpose::server
