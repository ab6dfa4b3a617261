// What a light range of a version answers, read from the wire form (see
// model/edge_checks.h): its fit's trained light and measured z, widened on a side
// whose edge held.
#pragma once

#include "luxpose/v1/luxpose.pb.h"

namespace luxpose {

inline double AnswersLuxFrom(const v1::RangeModel& r) {
  return r.has_lux_low() && r.lux_low().passed() ? r.lux_low().reach()
                                                 : r.fit().lux_min();
}

inline double AnswersLuxTo(const v1::RangeModel& r) {
  return r.has_lux_high() && r.lux_high().passed() ? r.lux_high().reach()
                                                   : r.fit().lux_max();
}

inline double AnswersZFrom(const v1::RangeModel& r) {
  return r.has_z_near() && r.z_near().passed() ? r.z_near().reach()
                                               : r.fit().measured_z_min_mm();
}

inline double AnswersZTo(const v1::RangeModel& r) {
  return r.has_z_far() && r.z_far().passed() ? r.z_far().reach()
                                             : r.fit().measured_z_max_mm();
}

}  // namespace luxpose
