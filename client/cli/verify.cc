// verify, drift: measurements of known truth judged by every live version, and what
// they reveal about each version over time.
#include <cmath>
#include <map>
#include <memory>

#include "client/answer_json.h"
#include "client/cli/commands.h"
#include "client/text_output.h"
#include "formats/verification_csv.h"
#include "wire/sample.h"

namespace luxpose::cli {
namespace {

using nlohmann::json;

struct VerifyOptions {
  std::string camera_id;
  double x = 0, y = 0, z = 0, lux = 0, true_z = 0;
  std::optional<double> true_x, true_y;
  bool has_measurement = false;
  std::string csv;
  double confidence = 0;
  bool allow_extrapolation = false;
  std::string since;
};

v1::VerifyRequest RequestOf(const VerifyOptions& o, const Verification& v) {
  v1::VerifyRequest req;
  req.set_camera_id(o.camera_id);
  wire::ToProto(v.measured, req.mutable_measurement());
  req.set_true_z_mm(v.true_z_mm);
  if (v.true_x_mm) req.set_true_x_mm(*v.true_x_mm);
  if (v.true_y_mm) req.set_true_y_mm(*v.true_y_mm);
  req.set_timestamp_us(v.measured_at_us);
  req.set_confidence(o.confidence);
  req.set_allow_extrapolation(o.allow_extrapolation);
  return req;
}

// The verifications asked for: one from the options, or every row of --csv.
Result<std::vector<Verification>> Asked(const VerifyOptions& o) {
  if (!o.csv.empty()) {
    auto rows = ReadVerificationCsv(o.csv);
    if (!rows.ok())
      return Status(rows.status().code(), o.csv + ": " + rows.status().message());
    return rows;
  }
  Verification v;
  v.measured = {o.x, o.y, o.z, o.lux};
  v.true_z_mm = o.true_z;
  v.true_x_mm = o.true_x;
  v.true_y_mm = o.true_y;
  return std::vector<Verification>{v};
}

// One alias's record over a --csv file's verifications.
struct AliasTally {
  int64_t version = 0;
  int answered = 0, refused = 0;
  double abs_z_error = 0;
  std::map<std::string, int> refused_by_reason;
};

void Tally(const v1::VerifyResponse& r, std::map<std::string, AliasTally>& by_alias) {
  for (const auto& a : r.answers()) {
    AliasTally& t = by_alias[a.alias()];
    t.version = a.version();
    if (a.answered()) {
      ++t.answered;
      t.abs_z_error += std::abs(a.z_error_mm());
    } else {
      ++t.refused;
      // A server from before refusal reasons sends the text alone.
      ++t.refused_by_reason[a.refusal_reason().empty() ? ShortRefusal(a.refusal())
                                                       : a.refusal_reason()];
    }
  }
}

json SummaryJson(size_t count, const std::map<std::string, AliasTally>& by_alias) {
  json aliases = json::object();
  for (const auto& [alias, t] : by_alias) {
    aliases[alias] = {
        {"version", t.version},
        {"answered", t.answered},
        {"refused", t.refused},
        {"refused_by_reason", t.refused_by_reason},
        {"live_mae_mm", t.answered ? json(t.abs_z_error / t.answered) : json(nullptr)}};
  }
  return {{"count", count}, {"by_alias", aliases}};
}

void PrintSummary(size_t count, const std::map<std::string, AliasTally>& by_alias) {
  Print("summary: {} verifications\n", count);
  for (const auto& [alias, t] : by_alias) {
    std::string reasons;
    for (const auto& [reason, n] : t.refused_by_reason)
      reasons += fmt::format("{}{} {}", reasons.empty() ? "" : ", ", reason, n);
    Print("  {} (v{}): {} answered, live MAE {}, {} refused{}\n", alias, t.version,
          t.answered,
          t.answered ? fmt::format("{:.3f} mm", t.abs_z_error / t.answered) : "-",
          t.refused, reasons.empty() ? "" : " (" + reasons + ")");
  }
}

int Verify(const VerifyOptions& o, const Globals& g, Client& client) {
  auto asked = Asked(o);
  if (!asked.ok()) return Fail(asked.status());
  json all = json::array();
  std::map<std::string, AliasTally> by_alias;
  for (size_t i = 0; i < asked->size(); ++i) {
    auto r = client.Verify(RequestOf(o, (*asked)[i]));
    if (!r.ok()) {
      if (o.csv.empty()) return Fail(r.status());
      // The rows before were stored: say which row failed, and how many went in.
      return Fail(
          Status(r.status().code(), o.csv + ": row " + std::to_string(i + 1) + " (" +
                                        std::to_string(i) +
                                        " stored before it): " + r.status().message()));
    }
    const double true_z = (*asked)[i].true_z_mm;
    auto print = [true_z](const v1::VerifyResponse& v) { PrintVerification(v, true_z); };
    if (o.csv.empty()) return Emit(g, *r, print);
    Tally(*r, by_alias);
    // Many: each row's text as it comes, the JSON as one document at the end.
    if (g.json) {
      all.push_back(ToJson(*r));
    } else {
      print(*r);
    }
  }
  const json many = {{"verifications", all},
                     {"summary", SummaryJson(asked->size(), by_alias)}};
  return Emit(g, many, [&] { PrintSummary(asked->size(), by_alias); });
}

int Drift(const VerifyOptions& o, const Globals& g, Client& client) {
  auto since = ParseSince(o.since);
  if (!since.ok()) return Fail(since.status());
  return Emit(g, client.Drift(o.camera_id, *since), PrintDrift);
}

void AddVerify(CLI::App& app, Globals& g) {
  auto o = std::make_shared<VerifyOptions>();
  auto* verify = app.add_subcommand(
      "verify",
      "judge every live version on measurements of known true position, and "
      "store them (never as training data)");
  verify->add_option("id", o->camera_id)->required();
  auto* x = verify->add_option("--x", o->x, "measured x (mm)");
  auto* y = verify->add_option("--y", o->y, "measured y (mm)");
  auto* z = verify->add_option("--z", o->z, "measured z (mm)");
  auto* lux = verify->add_option("--lux", o->lux, "light at the marker (lux)");
  auto* true_z = verify->add_option("--true-z", o->true_z, "true z (mm)");
  verify->add_option("--true-x", o->true_x, "true x (mm), when known");
  verify->add_option("--true-y", o->true_y, "true y (mm), when known");
  auto* csv = verify->add_option(
      "--csv", o->csv,
      "many verifications: columns measured_x_mm, measured_y_mm, measured_z_mm, lux, "
      "true_z_mm [, true_x_mm, true_y_mm, timestamp_us] (a run's CSV reads too)");
  verify->add_option("--confidence", o->confidence,
                     "confidence of the intervals judged, in (0, 1) (default 0.95)");
  verify->add_flag("--allow-extrapolation", o->allow_extrapolation,
                   "answer outside a version's trained span (flagged) instead of "
                   "recording its refusal");
  verify->add_flag("--json", g.json, "print exactly one JSON document");
  verify->callback([o, &g, x, y, z, lux, true_z, csv] {
    const size_t given =
        x->count() + y->count() + z->count() + lux->count() + true_z->count();
    if (csv->count() > 0 && given > 0)
      throw CLI::ValidationError("give --csv FILE or one measurement, not both");
    if (csv->count() == 0 && given != 5)
      throw CLI::ValidationError(
          "give --x, --y, --z, --lux and --true-z together, or --csv FILE");
    g.action = [o, &g](Client& c) { return Verify(*o, g, c); };
  });
}

void AddDrift(CLI::App& app, Globals& g) {
  auto o = std::make_shared<VerifyOptions>();
  auto* drift = app.add_subcommand(
      "drift",
      "each version's live error on the camera's verifications against what "
      "its training promised");
  drift->add_option("id", o->camera_id)->required();
  drift->add_option("--since", o->since, kSinceHelp);
  OnParsed(drift, g, [o, &g](Client& c) { return Drift(*o, g, c); });
}

}  // namespace

void AddVerifyCommands(CLI::App& app, Globals& g) {
  AddVerify(app, g);
  AddDrift(app, g);
}

}  // namespace luxpose::cli
