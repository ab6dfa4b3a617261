#include "model/folds.h"

#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace luxpose {

namespace {

// A true position on the kSamePositionMm grid as one key. Positions lie within
// +-kMaxPositionMm: 21 bits a coordinate.
uint64_t PositionKey(const Sample& s) {
  auto grid = [](double mm) {
    return static_cast<uint64_t>(std::llround(mm / kSamePositionMm) + (1 << 20)) &
           ((uint64_t{1} << 21) - 1);
  };
  return grid(s.true_x_mm) << 42 | grid(s.true_y_mm) << 21 | grid(s.true_z_mm);
}

}  // namespace

PositionGroups GroupByPosition(const std::vector<Sample>& samples) {
  std::unordered_map<uint64_t, size_t> number;
  PositionGroups out;
  out.of_row.reserve(samples.size());
  for (const Sample& s : samples) {
    auto [it, added] = number.emplace(PositionKey(s), number.size());
    out.of_row.push_back(it->second);
  }
  out.count = number.size();
  return out;
}

bool HoldsSeveralPositions(const std::vector<Sample>& samples) {
  for (const Sample& s : samples) {
    if (PositionKey(s) != PositionKey(samples.front())) return true;
  }
  return false;
}

FoldAssignment AssignFolds(const std::vector<Sample>& samples,
                           size_t max_leave_one_out_stops,
                           size_t max_leave_one_out_samples, int k_folds) {
  FoldAssignment out;
  out.positions = GroupByPosition(samples);
  const PositionGroups& groups = out.positions;
  const bool one_out = groups.count <= max_leave_one_out_stops &&
                       samples.size() <= max_leave_one_out_samples;
  out.folds = one_out ? static_cast<int>(groups.count) : k_folds;
  out.scheme = one_out ? "leave-one-stop-out" : "k-fold by stop";
  out.fold.resize(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const size_t g = groups.of_row[i];
    out.fold[i] = one_out ? static_cast<int>(g) : static_cast<int>(g % out.folds);
  }
  return out;
}

size_t StopsPredicted(const PositionGroups& positions, const std::vector<double>& pred) {
  std::vector<char> seen(positions.count);
  size_t distinct = 0;
  for (size_t i = 0; i < pred.size(); ++i) {
    if (std::isnan(pred[i])) continue;
    char& s = seen[positions.of_row[i]];
    distinct += !s;
    s = 1;
  }
  return distinct;
}

}  // namespace luxpose
