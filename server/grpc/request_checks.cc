#include "server/grpc/request_checks.h"

#include "common/text.h"
#include "model/interval.h"

namespace luxpose::server {

Result<double> ConfidenceOf(double requested) {
  if (requested == 0) return kDefaultConfidence;
  if (!(requested > 0 && requested < 1)) {
    return InvalidArgument("confidence " + ShowNumber(requested, 6) +
                           " is outside (0, 1); give e.g. 0.95, or 0 for the default");
  }
  return requested;
}

Status RequireInterval(const PredictOutcome& out, double requested) {
  if (requested == 0 || out.correction.has_interval) return Status();
  return FailedPrecondition("version " + std::to_string(out.version) + " cannot give a " +
                            std::to_string(requested * 100) +
                            "% interval: that needs at least " +
                            std::to_string(ResidualsNeeded(requested)) +
                            " held-out residuals; lower the confidence");
}

}  // namespace luxpose::server
