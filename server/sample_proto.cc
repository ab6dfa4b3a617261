#include "server/sample_proto.h"

namespace luxpose::server {

Sample FromProto(const v1::Sample& p) {
  Sample s;
  s.measured = {p.measured_x_mm(), p.measured_y_mm(), p.measured_z_mm(), p.lux()};
  s.true_x_mm = p.true_x_mm();
  s.true_y_mm = p.true_y_mm();
  s.true_z_mm = p.true_z_mm();
  if (p.has_stop()) s.stop = p.stop();
  return s;
}

Measurement FromProto(const v1::Measurement& p) {
  return {p.x_mm(), p.y_mm(), p.z_mm(), p.lux()};
}

}  // namespace luxpose::server
