// What a light range of a version answers, read from the wire form (see
// model/edge_checks.h): its fit's trained light and measured z, widened on a side
// whose edge held.
#pragma once

#include "luxpose/v1/model_version.pb.h"

namespace luxpose {

// How far one side answers: the edge check's reach where it passed, else `trained`.
inline double Reach(bool checked, const v1::EdgeCheck& e, double trained) {
  return checked && e.passed() ? e.reach() : trained;
}

inline double AnswersLuxFrom(const v1::RangeModel& r) {
  return Reach(r.has_lux_low(), r.lux_low(), r.fit().lux_min());
}
inline double AnswersLuxTo(const v1::RangeModel& r) {
  return Reach(r.has_lux_high(), r.lux_high(), r.fit().lux_max());
}
inline double AnswersZFrom(const v1::RangeModel& r) {
  return Reach(r.has_z_near(), r.z_near(), r.fit().measured_z_min_mm());
}
inline double AnswersZTo(const v1::RangeModel& r) {
  return Reach(r.has_z_far(), r.z_far(), r.fit().measured_z_max_mm());
}

}  // namespace luxpose
