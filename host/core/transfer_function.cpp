#include "host/core/transfer_function.h"

#include <algorithm>
#include <cmath>

namespace dtvr {

glm::dvec4 TransferFunction::evaluate(double x) const {
  if (points.empty()) return glm::dvec4(0.0);
  auto rgba = [](const std::array<double, 5>& p) { return glm::dvec4(p[1], p[2], p[3], p[4]); };
  if (x < points.front()[0]) return rgba(points.front());
  // The last point with p.x <= x holds at a step ("the later one holds").
  size_t i = 0;
  while (i + 1 < points.size() && points[i + 1][0] <= x) ++i;
  if (i + 1 == points.size()) return rgba(points.back());
  const auto& a = points[i];
  const auto& b = points[i + 1];
  const double w = (x - a[0]) / (b[0] - a[0]);  // b.x > x >= a.x, so b.x > a.x
  return glm::mix(rgba(a), rgba(b), w);
}

double TransferFunction::max_table_opacity(double x0, double x1, int table_size) const {
  const double n = std::max(table_size, 2) - 1;
  const double lo = std::floor(std::clamp(x0, 0.0, 1.0) * n) / n;
  const double hi = std::ceil(std::clamp(x1, 0.0, 1.0) * n) / n;
  return max_opacity(lo, hi);
}

double TransferFunction::max_opacity(double x0, double x1) const {
  double a = std::max(evaluate(x0).a, evaluate(x1).a);
  for (const auto& p : points)
    if (p[0] >= x0 && p[0] <= x1) a = std::max(a, p[4]);
  return a;
}

double TransferFunction::sigma_from_opacity(double a, double reference_distance) {
  return -std::log(1.0 - std::min(a, 1.0 - 1e-6)) / reference_distance;
}

double TransferFunction::sigma(double x) const {
  return sigma_from_opacity(evaluate(x).a, reference_distance);
}

double corrected_opacity(double a, double distance, double reference_distance) {
  return 1.0 - std::pow(1.0 - std::min(a, 1.0 - 1e-6), distance / reference_distance);
}

TransferTable make_transfer_table(const TransferFunction& tf, int n) {
  TransferTable t;
  t.sigma.resize(n);
  t.r.resize(n);
  t.g.resize(n);
  t.b.resize(n);
  for (int i = 0; i < n; ++i) {
    const double x = n > 1 ? double(i) / (n - 1) : 0.0;
    const glm::dvec4 c = tf.evaluate(x);
    t.sigma[i] = float(TransferFunction::sigma_from_opacity(c.a, tf.reference_distance));
    t.r[i] = float(c.r);
    t.g[i] = float(c.g);
    t.b[i] = float(c.b);
  }
  return t;
}

TransferTable make_cumulative_table(const TransferTable& t) {
  const size_t n = t.sigma.size();
  const double h = n > 1 ? 1.0 / double(n - 1) : 0.0;
  TransferTable c;
  c.sigma.assign(n, 0.0f);
  c.r = c.g = c.b = c.sigma;
  // Sums in double: float running sums would lose the small steps after a large total.
  double s = 0, sr = 0, sg = 0, sb = 0;
  // Exact integral over one cell of the product of two linear functions p and q:
  // h * (2 p0 q0 + p0 q1 + p1 q0 + 2 p1 q1) / 6.
  auto product = [h](double p0, double p1, double q0, double q1) {
    return h * (2 * p0 * q0 + p0 * q1 + p1 * q0 + 2 * p1 * q1) / 6.0;
  };
  for (size_t i = 1; i < n; ++i) {
    const double s0 = t.sigma[i - 1], s1 = t.sigma[i];
    s += h * (s0 + s1) / 2;
    sr += product(s0, s1, t.r[i - 1], t.r[i]);
    sg += product(s0, s1, t.g[i - 1], t.g[i]);
    sb += product(s0, s1, t.b[i - 1], t.b[i]);
    c.sigma[i] = float(s);
    c.r[i] = float(sr);
    c.g[i] = float(sg);
    c.b[i] = float(sb);
  }
  return c;
}

}  // namespace dtvr
