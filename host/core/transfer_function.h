// The transfer function of SPEC §2: piecewise-linear RGBA over the TF coordinate x in
// [0, 1], opacity `a` defined for a slab of thickness `reference_distance`.
#pragma once
#include <array>
#include <vector>

#include <glm/glm.hpp>

namespace dtvr {

struct TransferFunction {
  std::vector<std::array<double, 5>> points;  // [x, r, g, b, a], x non-decreasing
  double reference_distance = 1.0;

  // Colour and opacity at x (post-classification, linear between points; at a step the
  // later point holds; outside the points the end points hold).
  glm::dvec4 evaluate(double x) const;
  // Extinction sigma(x) = -ln(1 - min(a, 1 - 1e-6)) / reference_distance.
  double sigma(double x) const;
  static double sigma_from_opacity(double a, double reference_distance);
  // The largest opacity over [x0, x1] (at the ends or at points inside: the TF is
  // piecewise linear). Zero means a value range that the TF hides completely.
  double max_opacity(double x0, double x1) const;
  // The same for what the device's table of `table_size` entries gives over [x0, x1]:
  // the table interpolates linearly between entries i / (table_size - 1), so a value just
  // outside the TF's support shares a table cell with one inside it and gets a little
  // opacity. Widening the range to the enclosing entries makes "zero" exact for skipping.
  double max_table_opacity(double x0, double x1, int table_size) const;
};

// Opacity correction of SPEC §2: alpha = 1 - (1 - a)^(distance / reference_distance).
double corrected_opacity(double a, double distance, double reference_distance);

// Tables sampled at n evenly spaced x = i / (n - 1), as the kernels read them
// (structure of arrays: PoCL vectorizes SoA loads, not interleaved RGBA).
struct TransferTable {
  std::vector<float> sigma, r, g, b;
};
TransferTable make_transfer_table(const TransferFunction& tf, int n);

// Pre-integrated classification (quality.preintegrated): running integrals over x of the
// table as the kernels interpolate it (piecewise linear between entries), at the same n
// entries: sigma[i] = integral_0^x_i sigma(x) dx, r[i] = integral_0^x_i sigma(x) r(x) dx
// (likewise g, b). A segment whose scalar runs linearly from xf to xb over length L has
// optical depth L * (sigma(xb) - sigma(xf)) / (xb - xf) and sigma-weighted mean colour
// (r(xb) - r(xf)) / (sigma(xb) - sigma(xf)), whatever L is; integrating the interpolated
// table exactly (not the TF) keeps the xb -> xf limit equal to the plain table lookup.
TransferTable make_cumulative_table(const TransferTable& table);

}  // namespace dtvr
