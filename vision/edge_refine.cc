#include "vision/edge_refine.h"

#include <algorithm>
#include <cmath>

namespace luxpose::vision {
namespace {

struct Line {
  cv::Point2d point, direction;  // direction has unit length
};

double Sample(const cv::Mat& gray, double x, double y) {
  int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= gray.cols || y0 + 1 >= gray.rows) return NAN;
  double fx = x - x0, fy = y - y0;
  const uchar* r0 = gray.ptr<uchar>(y0);
  const uchar* r1 = gray.ptr<uchar>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) +
         fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

// Where across the edge at `p` (along unit `normal`, within +-reach) the intensity
// steps most steeply; NAN when there is no clear step.
double EdgeOffset(const cv::Mat& gray, cv::Point2d p, cv::Point2d normal, double reach) {
  constexpr double kStep = 0.5;
  int n = static_cast<int>(std::ceil(reach / kStep));
  std::vector<double> profile;
  for (int k = -n - 1; k <= n + 1; ++k) {
    cv::Point2d q = p + normal * (k * kStep);
    profile.push_back(Sample(gray, q.x, q.y));
    if (std::isnan(profile.back())) return NAN;
  }
  // Central differences; around the strongest one, their centroid: unbiased for a
  // sharp edge (whose differences form a flat-topped plateau) and for a symmetric blur.
  std::vector<double> grad(profile.size(), 0);
  for (size_t k = 1; k + 1 < profile.size(); ++k)
    grad[k] = std::abs(profile[k + 1] - profile[k - 1]);
  int best =
      static_cast<int>(std::max_element(grad.begin() + 1, grad.end() - 1) - grad.begin());
  if (grad[best] < 8) return NAN;
  constexpr int kHalf = 3;
  int lo = std::max(1, best - kHalf);
  int hi = std::min(static_cast<int>(grad.size()) - 2, best + kHalf);
  double floor = std::min(grad[lo], grad[hi]);
  double sum = 0, moment = 0;
  for (int k = lo; k <= hi; ++k) {
    double w = std::max(0.0, grad[k] - floor);
    sum += w;
    moment += w * k;
  }
  if (sum <= 0) return NAN;
  return (moment / sum - (n + 1)) * kStep;
}

// The line through the strongest steps along one side, fitted by total least squares.
bool FitEdge(const cv::Mat& gray, cv::Point2d from, cv::Point2d to, double reach,
             Line& line) {
  cv::Point2d d = to - from;
  double length = std::hypot(d.x, d.y);
  if (length < 4) return false;
  d /= length;
  cv::Point2d normal(-d.y, d.x);
  int samples = std::clamp(static_cast<int>(length), 4, 64);
  std::vector<cv::Point2d> points;
  for (int i = 0; i < samples; ++i) {
    // The middle 70% of the side: near the corners the other edge's step interferes.
    double t = 0.15 + 0.7 * (i + 0.5) / samples;
    cv::Point2d p = from + (to - from) * t;
    double offset = EdgeOffset(gray, p, normal, reach);
    if (!std::isnan(offset)) points.push_back(p + normal * offset);
  }
  if (points.size() * 2 < static_cast<size_t>(samples)) return false;
  cv::Point2d mean(0, 0);
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& p : points) {
    cv::Point2d q = p - mean;
    sxx += q.x * q.x;
    sxy += q.x * q.y;
    syy += q.y * q.y;
  }
  double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  line = {mean, {std::cos(angle), std::sin(angle)}};
  return true;
}

bool Intersect(const Line& a, const Line& b, cv::Point2d& out) {
  double cross = a.direction.x * b.direction.y - a.direction.y * b.direction.x;
  if (std::abs(cross) < 1e-3) return false;
  cv::Point2d w = b.point - a.point;
  double t = (w.x * b.direction.y - w.y * b.direction.x) / cross;
  out = a.point + a.direction * t;
  return true;
}

}  // namespace

bool RefineCornersFromEdges(const cv::Mat& gray, std::vector<cv::Point2f>& corners,
                            double reach_px) {
  if (corners.size() != 4) return false;
  Line edges[4];
  for (int k = 0; k < 4; ++k) {
    if (!FitEdge(gray, corners[k], corners[(k + 1) % 4], reach_px, edges[k]))
      return false;
  }
  std::vector<cv::Point2f> refined(4);
  for (int k = 0; k < 4; ++k) {
    cv::Point2d c;
    // Corner k is where the side ending in it meets the side starting from it.
    if (!Intersect(edges[(k + 3) % 4], edges[k], c)) return false;
    // A corner that moved further than the search reach came from a wrong edge.
    if (cv::norm(c - cv::Point2d(corners[k])) > 2 * reach_px) return false;
    refined[k] = cv::Point2f(static_cast<float>(c.x), static_cast<float>(c.y));
  }
  corners = refined;
  return true;
}

}  // namespace luxpose::vision
