// What a light range of a version answers, read from the wire form (see
// model/lux_edges.h): its fit's trained light, widened on a side whose edge held.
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

}  // namespace luxpose
