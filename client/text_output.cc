#include "client/text_output.h"

#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "client/range_view.h"
#include "common/clock.h"
#include "model/light_ranges.h"

namespace luxpose {
namespace {

// An upper range bound: "inf" for the open last range.
std::string Hi(double v) { return std::isinf(v) ? "inf" : fmt::format("{:g}", v); }

template <typename Repeated>
std::string Joined(const Repeated& items, std::string_view separator = ",") {
  return fmt::format("{}", fmt::join(items, separator));
}

void PrintFitRow(const std::string& name, int64_t samples, const v1::Fit& f, bool extra) {
  const auto& c = f.coef();
  Print("  {:<22} {:>7} {:>10.3f} {:>9.4f} {:>9.4f} {:>9.5f} {:>9.5f}", name, samples,
        c.intercept(), c.x(), c.y(), c.z(), c.lux());
  if (extra) Print(" {:>11.4g} {:>11.4g}", c.z2(), c.lux_z());
  Print(" {:>7.4f} {:>8.3f} {:>8.3f}\n", f.figures().r2(), f.figures().mae_mm(),
        f.figures().rmse_mm());
  if (!f.dropped_features().empty()) {
    Print("  {:<22} constant, left out: {}\n", "", Joined(f.dropped_features(), ", "));
  }
}

// The fit of each light range, then the published simple fit.
// The range's trained span, what it answers, and the light inside the range it does
// not answer (refused there unless extrapolation is allowed).
void PrintCoverage(const v1::RangeModel& r) {
  const v1::Fit& f = r.fit();
  std::string line =
      fmt::format("tested lux {:.1f}..{:.1f}, measured z {:.1f}..{:.1f} mm", f.lux_min(),
                  f.lux_max(), f.measured_z_min_mm(), f.measured_z_max_mm());
  if (f.has_image_x_min()) {
    line +=
        fmt::format(", x/z {:.3f}..{:.3f}, y/z {:.3f}..{:.3f} (+-0.005)", f.image_x_min(),
                    f.image_x_max(), f.image_y_min(), f.image_y_max());
  } else if (f.has_measured_x_min_mm()) {
    line += fmt::format(", x {:.1f}..{:.1f}, y {:.1f}..{:.1f} mm (+-5)",
                        f.measured_x_min_mm(), f.measured_x_max_mm(),
                        f.measured_y_min_mm(), f.measured_y_max_mm());
  }
  if (AnswersLuxFrom(r) != f.lux_min() || AnswersLuxTo(r) != f.lux_max() ||
      AnswersZFrom(r) != f.measured_z_min_mm() || AnswersZTo(r) != f.measured_z_max_mm())
    line += fmt::format(
        "; answers lux {:.1f}..{:.1f}, z {:.1f}..{:.1f} mm (edges held out and covered)",
        AnswersLuxFrom(r), AnswersLuxTo(r), AnswersZFrom(r), AnswersZTo(r));
  std::vector<std::string> gaps;
  if (AnswersLuxFrom(r) > r.lux_lo())
    gaps.push_back(fmt::format("[{:g}, {:.1f})", r.lux_lo(), AnswersLuxFrom(r)));
  if (AnswersLuxTo(r) < r.lux_hi())
    gaps.push_back(fmt::format("({:.1f}, {})", AnswersLuxTo(r), Hi(r.lux_hi())));
  if (!gaps.empty()) line += "; light not tested: " + Joined(gaps, " and ") + " lux";
  Print("  {:<22} {:>7}  {}\n", "", "", line);
}

void PrintFits(const v1::ModelVersion& m) {
  const bool extra =
      std::any_of(m.features().begin(), m.features().end(),
                  [](const std::string& f) { return f == "z2" || f == "lux_z"; });
  Print("  true_z = intercept + x*measured_x + y*measured_y + z*measured_z + lux*lux{}\n",
        extra ? " + z2*measured_z^2 + lux_z*lux*measured_z" : "");
  Print("  {:<22} {:>7} {:>10} {:>9} {:>9} {:>9} {:>9}", "model", "samples", "intercept",
        "x", "y", "z", "lux");
  if (extra) Print(" {:>11} {:>11}", "z2", "lux_z");
  Print(" {:>7} {:>8} {:>8}\n", "R2", "MAE mm", "RMSE mm");
  for (const auto& r : m.ranges()) {
    std::string name =
        fmt::format("{} [{:g}, {}) lux", r.index(), r.lux_lo(), Hi(r.lux_hi()));
    if (r.has_fit()) {
      PrintFitRow(name, r.samples(), r.fit(), extra);
      PrintCoverage(r);
      if (r.fallback())
        Print("  {:<22} {:>7}  served by the one-range fit: {}\n", "", "",
              r.skipped_reason());
    } else {
      Print("  {:<22} {:>7}  skipped: {}\n", name, r.samples(), r.skipped_reason());
    }
  }
  PrintFitRow("published simple", m.sample_count(), m.simple(), extra);
}

void PrintHoldout(const v1::ModelVersion& m) {
  const auto& h = m.holdout();
  Print("  mean |z error| (mm)          in-sample   held-out   nested ({}, {} folds)\n",
        h.scheme(), h.folds());
  Print("    raw tracker               {:>9.3f}   {:>9.3f}\n", m.raw().mae_mm(),
        h.raw().mae_mm());
  Print("    published simple          {:>9.3f}   {:>9.3f}\n",
        m.simple().figures().mae_mm(), h.simple().mae_mm());
  Print("    {:<26}{:>9.3f}   {:>9.3f}  {:>9.3f}\n",
        fmt::format("served ({})", m.method()), m.ranged().mae_mm(), h.ranged().mae_mm(),
        h.nested().mae_mm());
  Print("  served correction: {:.2f}% below raw in-sample, {:.2f}% held-out\n",
        m.ranged().reduction_pct(), h.ranged().reduction_pct());
}

void PrintCandidates(const v1::ModelVersion& m) {
  Print("  candidates (MAE mm)   {:<22} {:<16} {:>9} {:>9} {:>9} {:>6}\n", "features",
        "boundaries lux", "in-sample", "held-out", "nested", "stops");
  for (const auto& c : m.candidates()) {
    std::string b = c.boundaries_lux().empty()
                        ? "-"
                        : fmt::format("{:g}", fmt::join(c.boundaries_lux(), ","));
    if (c.shrink() > 0) b += fmt::format(" s{:g}", c.shrink());
    Print("    {:<19} {:<22} {:<16} {:>9.3f} {:>9.3f} {:>9.3f} {:>6}{}\n", c.method(),
          Joined(c.features()), b, c.in_sample().mae_mm(), c.holdout().mae_mm(),
          c.nested().mae_mm(), c.stops(),
          c.served()   ? "  <- serves"
          : c.chosen() ? "  (method's pick)"
                       : "");
  }
  Print("  methods, choices redone in every fold (nested MAE mm):");
  for (const auto& s : m.methods())
    Print(" {} {:.3f} ({} stops)", s.method(), s.nested().mae_mm(), s.stops());
  Print("\n");
  if (std::any_of(m.candidates().begin(), m.candidates().end(),
                  [](const v1::Candidate& c) { return c.shrink() > 0; }))
    Print(
        "    (s: the strength fixed-shrunk pulls each range's slopes toward the "
        "one-range "
        "fit with)\n");
  for (const auto& s : m.methods()) {
    if (!s.not_compared().empty())
      Print("    {} not compared: {}\n", s.method(), s.not_compared());
  }
}

// "    scales: constant 95.1% ±10.1 mm (score 23.1) valid; lux ... <- serves"
void PrintScales(const v1::IntervalCalibration& ic) {
  if (ic.scale_candidates().empty()) return;
  std::string line;
  for (const v1::ScaleCandidate& c : ic.scale_candidates()) {
    if (!line.empty()) line += "; ";
    line += fmt::format("{} {:.1f}% ±{:.1f} mm (score {:.1f}){}", c.kind(),
                        100 * c.coverage(), c.mean_half_width_mm(),
                        c.mean_interval_score_mm(),
                        c.chosen()  ? " <- serves"
                        : c.valid() ? ""
                                    : " under-covers");
  }
  Print(
      "    scales judged (valid: coverage >= {:.1f}% over {} stops, and within noise in "
      "each depth third): {}\n",
      100 * ic.required_coverage(), ic.stops(), line);
}

}  // namespace

std::string BoundariesText(const google::protobuf::RepeatedField<double>& boundaries) {
  return boundaries.empty() ? "(one range)"
                            : FormatBoundaries(std::vector<double>(boundaries.begin(),
                                                                   boundaries.end()));
}

namespace {

std::string IntrinsicsText(const v1::Intrinsics& in) {
  std::string terms;
  for (double d : in.distortion())
    terms += fmt::format("{}{:.6g}", terms.empty() ? "" : " ", d);
  return fmt::format(
      "{}x{} px, fx {:.2f} fy {:.2f} cx {:.2f} cy {:.2f} px, {} distortion{}{}",
      in.width(), in.height(), in.fx(), in.fy(), in.cx(), in.cy(),
      in.distortion_model() == v1::DISTORTION_MODEL_FISHEYE ? "fisheye"
                                                            : "radial-tangential",
      terms.empty() ? " none" : ": ", terms);
}

std::string MarkerText(const v1::MarkerSpec& m) {
  std::string ids;
  for (int id : m.marker_ids()) ids += fmt::format("{}{}", ids.empty() ? "" : ",", id);
  return fmt::format("{}, side {:.1f} mm, tracks {}", m.dictionary(), m.side_mm(),
                     ids.empty() ? "any id" : "ids " + ids);
}

}  // namespace

void PrintCamera(const v1::Camera& c) {
  Print(
      "camera {}\n  cell: {}\n  description: {}\n  created: {}\n"
      "  light ranges: {} lux\n  min samples per range: {}\n  serving version: {}\n",
      c.id(), c.cell_id().empty() ? "-" : c.cell_id(),
      c.description().empty() ? "-" : c.description(), IsoUtc(c.created_at_unix()),
      BoundariesText(c.boundaries_lux()), c.min_samples_per_range(),
      c.serving_version() ? fmt::format("v{}", c.serving_version())
                          : std::string("none (no model trained yet)"));
  std::map<std::string, int64_t> aliases(c.aliases().begin(), c.aliases().end());
  for (const auto& [alias, version] : aliases)
    Print("  alias {} -> v{}\n", alias, version);
  if (c.has_intrinsics()) Print("  intrinsics: {}\n", IntrinsicsText(c.intrinsics()));
  if (c.has_marker()) Print("  marker: {}\n", MarkerText(c.marker()));
  if (!c.has_intrinsics())
    Print("  frames: not detected here (the camera sends poses from its own tracker)\n");
}

void PrintCameras(const v1::ListCamerasResponse& r) {
  Print("{:<24} {:<16} {:<16} {:>8}\n", "camera", "cell", "ranges (lux)", "serving");
  for (const auto& c : r.cameras()) {
    Print("{:<24} {:<16} {:<16} {:>8}\n", c.id(), c.cell_id(),
          BoundariesText(c.boundaries_lux()),
          c.serving_version() ? fmt::format("v{}", c.serving_version()) : "-");
  }
}

void PrintRuns(const v1::ListRunsResponse& r) {
  Print("{:>6} {:>8} {:>15} {:>21}  {}\n", "run", "samples", "lux", "measured z (mm)",
        "source");
  for (const auto& run : r.runs()) {
    Print("{:>6} {:>8} {:>7.1f}..{:<6.1f} {:>9.1f}..{:<9.1f}  {} {}\n", run.id(),
          run.samples(), run.lux_min(), run.lux_max(), run.measured_z_min_mm(),
          run.measured_z_max_mm(), run.source_file(), run.note());
  }
}

void PrintUpload(const v1::UploadRunResponse& r, const std::string& camera_id) {
  if (r.replayed()) {
    Print(
        "run {} of camera {} was already stored with this idempotency key ({} samples); "
        "nothing stored again\n",
        r.run_id(), camera_id, r.accepted());
    return;
  }
  Print("stored run {} for camera {}: {} samples accepted, {} rejected\n", r.run_id(),
        camera_id, r.accepted(), r.rejected());
  for (const auto& e : r.errors()) {
    Print("  sample {} {}{}: {}\n", e.row(),
          e.source().empty() ? "" : "(" + e.source() + ") ", e.field(), e.reason());
  }
  if (r.detections_size() > 0) {
    double spread = 0, found = 0, used = 0, outliers = 0;
    bool several = false;
    for (const auto& d : r.detections()) {
      spread += d.z_spread_mm();
      found += d.frames_found();
      used += d.frames_used();
      outliers += d.frames_outliers();
      several |= d.frames() > 1;
    }
    Print(
        "  measured from frames: {} stops, marker found in {:.0f} of {:.0f} frames used, "
        "{:.0f} outlier(s) left out, mean z spread {:.3f} mm\n",
        r.detections_size(), found, used, outliers, spread / r.detections_size());
    if (several) PrintStopFrames(r);
  }
  for (const std::string& w : r.warnings()) Print("warning: {}\n", w);
}

void PrintStopFrames(const v1::UploadRunResponse& r) {
  Print("    row  frames  dropped  used  found  outliers   measured z  z spread\n");
  for (const auto& d : r.detections()) {
    Print("  {:5d}  {:6d}  {:7d}  {:4d}  {:5d}  {:8d}  {:11.3f}  {:8.3f}\n", d.row(),
          d.frames(), d.frames() - d.frames_used(), d.frames_used(), d.frames_found(),
          d.frames_outliers(), d.measured_z_mm(), d.z_spread_mm());
  }
}

namespace {

// "    by depth: near [220, 500) mm 100.0% of 28 (±3.2 mm); ..."
void PrintCoverageGroups(
    const char* what,
    const google::protobuf::RepeatedPtrField<v1::CoverageGroup>& groups) {
  if (groups.empty()) return;
  std::string line;
  for (const v1::CoverageGroup& g : groups) {
    if (!line.empty()) line += "; ";
    line += g.count() > 0
                ? fmt::format("{} {:.1f}% of {} (±{:.1f} mm)", g.label(),
                              100 * g.coverage(), g.count(), g.mean_half_width_mm())
                : fmt::format("{} no samples", g.label());
  }
  Print("    {}: {}\n", what, line);
}

}  // namespace

void PrintModel(const v1::ModelVersion& m) {
  if (!m.quarantined().empty()) {
    Print(
        "camera {}: model version {} is quarantined and serves nothing: {}\n"
        "  point its aliases at a sound version (models activate), or delete it\n",
        m.camera_id(), m.version(), m.quarantined());
    return;
  }
  Print(
      "camera {}: model version {}, {} samples from run(s) {}\n"
      "  serving: {}, light ranges {} lux, features {}\n",
      m.camera_id(), m.version(), m.sample_count(), Joined(m.run_ids()), m.method(),
      BoundariesText(m.boundaries_lux()), Joined(m.features()));
  for (const v1::FeatureSupport& f : m.feature_support())
    if (!f.identifiable()) Print("  {}\n", f.note());
  PrintFits(m);
  PrintHoldout(m);
  if (m.candidates_size() > 0) PrintCandidates(m);
  const auto& ic = m.interval();
  if (ic.count() > 0) {
    Print(
        "  {:.0f}% prediction interval, width following {}: held-out coverage {:.1f}% of "
        "{} samples\n",
        100 * ic.confidence(), ic.scale().kind().empty() ? "constant" : ic.scale().kind(),
        100 * ic.coverage(), ic.count());
    PrintScales(ic);
    PrintCoverageGroups("by depth", ic.coverage_by_depth());
    PrintCoverageGroups("by light", ic.coverage_by_range());
  }
  for (const auto* l : {&m.lateral_x(), &m.lateral_y()}) {
    if (!l->note().empty()) Print("  {}\n", l->note());
  }
  for (const std::string& w : m.warnings()) Print("warning: {}\n", w);
}

void PrintModels(const v1::ListModelsResponse& r) {
  Print("{:>8} {:>8} {:<14} {:>12} {:>12} {:>14} {:>14}  {}\n", "version", "samples",
        "ranges (lux)", "raw MAE mm", "ranged MAE", "held-out simple", "held-out ranged",
        "aliases");
  for (const auto& m : r.versions()) {
    Print("{:>8} {:>8} {:<14} {:>12.3f} {:>12.3f} {:>14.3f} {:>14.3f}  {}\n", m.version(),
          m.sample_count(), BoundariesText(m.boundaries_lux()), m.raw().mae_mm(),
          m.ranged().mae_mm(), m.holdout().simple().mae_mm(),
          m.holdout().ranged().mae_mm(), Joined(m.aliases()));
    if (!m.quarantined().empty()) Print("{:>8} quarantined: {}\n", "", m.quarantined());
  }
}

void PrintPrediction(const v1::Prediction& p) {
  Print(
      "corrected z {:.3f} mm (measured {:.3f} mm), x {:.3f} y {:.3f} mm; light range {} "
      "[{:g}, {}) lux, version {}{}\n",
      p.z_mm(), p.measured().z_mm(), p.x_mm(), p.y_mm(), p.range(), p.range_lux_lo(),
      Hi(p.range_lux_hi()), p.version(), p.extrapolated() ? " (extrapolated)" : "");
  PrintInterval(p);
  PrintRobotFrameAndPassThrough(p);
}

void PrintRobotFrameAndPassThrough(const v1::Prediction& p) {
  if (p.has_robot_x_mm()) {
    Print("  robot frame: x {:.3f} y {:.3f} z {:.3f} mm (extrinsics {})\n",
          p.robot_x_mm(), p.robot_y_mm(), p.robot_z_mm(), p.extrinsics_id());
    if (p.has_robot_z_lo())
      Print(
          "  robot frame: the z interval runs from ({:.3f}, {:.3f}, {:.3f}) to ({:.3f}, "
          "{:.3f}, {:.3f}) mm\n",
          p.robot_z_lo().x_mm(), p.robot_z_lo().y_mm(), p.robot_z_lo().z_mm(),
          p.robot_z_hi().x_mm(), p.robot_z_hi().y_mm(), p.robot_z_hi().z_mm());
  }
  if (!p.x_corrected() || !p.y_corrected()) {
    Print(
        "  {} passed through along the measured ray (the version's runs did not move "
        "it)\n",
        !p.x_corrected() && !p.y_corrected() ? "x and y"
        : !p.x_corrected()                   ? "x"
                                             : "y");
  }
}

void PrintVerification(const v1::VerifyResponse& r, double true_z) {
  Print("verification {} (true z {:.3f} mm):\n", r.verification_id(), true_z);
  for (const auto& a : r.answers()) {
    if (!a.answered()) {
      Print("  {} (version {}): refused: {}\n", a.alias(), a.version(), a.refusal());
      continue;
    }
    const auto& p = a.prediction();
    Print("  {} (version {}): z {:.3f} mm, error {:+.3f} mm{}{}\n", a.alias(),
          a.version(), p.z_mm(), a.z_error_mm(),
          p.confidence() > 0 ? fmt::format(", {:.0f}% interval [{:.3f}, {:.3f}] {}",
                                           100 * p.confidence(), p.z_lo_mm(), p.z_hi_mm(),
                                           a.covered() ? "holds it" : "misses it")
                             : std::string(),
          p.extrapolated() ? " (extrapolated)" : "");
  }
}

namespace {

// "92.9% of 14", or "none (no intervals)".
std::string CoverageText(double coverage, int64_t with_interval) {
  return with_interval > 0 ? fmt::format("{:.1f}% of {}", 100 * coverage, with_interval)
                           : std::string("none (no intervals)");
}

}  // namespace

void PrintDrift(const v1::DriftResponse& r) {
  Print("camera {}: {} verifications\n", r.camera_id(), r.verifications());
  for (const auto& d : r.versions()) {
    Print(
        "  version {} ({}): {} verifications, {} answered; live MAE {:.3f} mm against "
        "nested {:.3f} mm ({:.2f}x); coverage {}\n",
        d.version(), d.alias(), d.verifications(), d.answered(), d.live_mae_mm(),
        d.nested_mae_mm(), d.live_to_nested(),
        CoverageText(d.live_coverage(), d.with_interval()));
    Print(
        "    verified lux [{:g}, {:g}], z [{:.0f}, {:.0f}] mm; trained lux [{:g}, {:g}], "
        "z [{:.0f}, {:.0f}] mm; {} outside the trained lux\n",
        d.lux_min(), d.lux_max(), d.z_min_mm(), d.z_max_mm(), d.trained_lux_min(),
        d.trained_lux_max(), d.trained_z_min_mm(), d.trained_z_max_mm(), d.outside_lux());
  }
}

namespace {

const char* VerdictText(v1::CompareVerdict v) {
  switch (v) {
    case v1::COMPARE_VERDICT_CANDIDATE_BETTER:
      return "the candidate is closer to the truth (the 95% interval lies below 0)";
    case v1::COMPARE_VERDICT_BASELINE_BETTER:
      return "the baseline is closer to the truth (the 95% interval lies above 0)";
    case v1::COMPARE_VERDICT_UNDECIDED:
      return "no difference shown (the 95% interval holds 0): verify more";
    default:
      return "too few pairs to judge (3 at least)";
  }
}

}  // namespace

void PrintCompare(const v1::CompareResponse& r) {
  Print("camera {}: {} verifications asked both, {} pairs answered by both\n",
        r.camera_id(), r.verifications(), r.pairs());
  for (const auto* s : {&r.baseline(), &r.candidate()}) {
    Print("  {} (version {}): live MAE {:.3f} mm (nested {:.3f} mm); coverage {}\n",
          s->alias(), s->version(), s->mae_mm(), s->nested_mae_mm(),
          CoverageText(s->coverage(), s->with_interval()));
  }
  Print(
      "  {} - {}: mean |error| difference {:+.3f} mm (se {:.3f}, 95% [{:+.3f}, "
      "{:+.3f}]); "
      "closer in {} pairs, farther in {}, tied in {}\n",
      r.candidate().alias(), r.baseline().alias(), r.mean_difference_mm(),
      r.difference_se_mm(), r.difference_lo_mm(), r.difference_hi_mm(),
      r.candidate_closer(), r.baseline_closer(), r.ties());
  Print("  verdict: {}\n", VerdictText(r.verdict()));
}

namespace {

void PrintTransform(const v1::Extrinsics& e) {
  Print(
      "  rotation {:.4f}° about ({:.4f}, {:.4f}, {:.4f}); translation ({:.3f}, {:.3f}, "
      "{:.3f}) mm{}\n",
      e.angle_deg(), e.axis().x_mm(), e.axis().y_mm(), e.axis().z_mm(),
      e.translation().x_mm(), e.translation().y_mm(), e.translation().z_mm(),
      e.scale() != 1 ? fmt::format("; scale {:.6f}", e.scale()) : std::string());
}

}  // namespace

void PrintExtrinsics(const v1::ExtrinsicsResponse& r) {
  if (!r.has_extrinsics()) {
    Print("camera {}: no extrinsics (answers are in the camera's frame only)\n",
          r.camera_id());
    return;
  }
  const v1::Extrinsics& e = r.extrinsics();
  // "open": the server took the change from a caller without a token (no --tokens).
  Print("camera {}: extrinsics {} (robot_T_camera), from {}, set by {}\n", r.camera_id(),
        e.id(),
        e.source() == "pairs" ? std::to_string(e.pairs()) + " point pairs" : "a matrix",
        e.set_by() == "open"
            ? "a caller without a token (the server runs without --tokens)"
            : e.set_by());
  PrintTransform(e);
  if (e.source() == "pairs")
    Print("  fit: RMS {:.3f} mm, largest residual {:.3f} mm\n", e.rms_mm(),
          e.max_residual_mm());
  for (int i = 0; i < r.residuals_mm_size(); ++i)
    Print("    pair {}: residual {:.3f} mm\n", i + 1, r.residuals_mm(i));
}

void PrintExtrinsicsHistory(const v1::ExtrinsicsHistory& h) {
  Print("camera {}: {} extrinsics changes, in force: {}\n", h.camera_id(),
        h.changes_size(),
        h.current_id() > 0 ? std::to_string(h.current_id()) : std::string("none"));
  for (const auto& c : h.changes()) {
    Print("  {} {} by {} at {}{}\n", c.id(),
          c.cleared() ? "cleared" : "set from " + c.extrinsics().source(), c.set_by(),
          IsoUtc(c.set_at_unix()), c.rolled_back() ? " (rolled back)" : "");
    if (!c.cleared()) PrintTransform(c.extrinsics());
  }
}

void PrintInterval(const v1::Prediction& p) {
  if (p.confidence() > 0 && p.x_sd_mm() > 0)
    Print("  {:.0f}% interval: x in [{:.3f}, {:.3f}] mm (sd {:.3f} mm)\n",
          100 * p.confidence(), p.x_lo_mm(), p.x_hi_mm(), p.x_sd_mm());
  if (p.confidence() > 0 && p.y_sd_mm() > 0)
    Print("  {:.0f}% interval: y in [{:.3f}, {:.3f}] mm (sd {:.3f} mm)\n",
          100 * p.confidence(), p.y_lo_mm(), p.y_hi_mm(), p.y_sd_mm());
  if (p.confidence() > 0) {
    Print("  {:.0f}% interval: z in [{:.3f}, {:.3f}] mm (sd {:.3f} mm)\n",
          100 * p.confidence(), p.z_lo_mm(), p.z_hi_mm(), p.z_sd_mm());
  }
}

void PrintFramePrediction(const v1::FramePredictResponse& r) {
  for (const auto& m : r.markers()) {
    const auto& p = m.prediction();
    Print(
        "marker {}: corrected z {:.3f} mm (measured {:.3f} mm), x {:.3f} y {:.3f} mm; "
        "light range {}, version {}{}\n",
        m.detection().id(), p.z_mm(), p.measured().z_mm(), p.x_mm(), p.y_mm(), p.range(),
        p.version(), p.extrapolated() ? " (extrapolated)" : "");
    PrintInterval(p);
    PrintRobotFrameAndPassThrough(p);
  }
}

void PrintDetections(const v1::DetectResponse& r) {
  Print("{} marker(s), tracked marker {}, {} candidates rejected, {:.1f} ms\n",
        r.markers_size(), r.found() ? "found" : "NOT found", r.rejected_candidates(),
        r.detect_ms());
  if (r.markers_size() > 0) {
    Print("  {:>4} {:>7} {:>9} {:>9} {:>9} {:>10} {:>9} {:>8}\n", "id", "tracked", "x mm",
          "y mm", "z mm", "reproj px", "ambiguity", "side px");
  }
  for (const auto& m : r.markers()) {
    Print("  {:>4} {:>7} {:>9.2f} {:>9.2f} {:>9.2f} {:>10.3f} {:>9.3f} {:>8.1f}\n",
          m.id(), m.tracked() ? "yes" : "no", m.x_mm(), m.y_mm(), m.z_mm(),
          m.reprojection_px(), m.ambiguity(), m.side_px());
  }
}

}  // namespace luxpose
