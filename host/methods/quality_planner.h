// quality.error_target: the cheapest slice spacing and light resolution predicted to
// keep the image's RMS error against the integral of SPEC §2 below a target.
//
// The prediction comes from a pilot: eight small renders (the scene's view, light and
// TF at <= 64 pixels a side) whose differences from the finest of each series give the
// error's size and order in each setting (quality_planner.cpp says why this estimator):
//   spacing h at 2, 1, 1/2, 1/4 voxel (light 64)   -> E_s(h) = a h^p,
//   light resolution L at 64..512 (spacing 1 voxel) -> E_l(L) = b L^-q,
// with E(h, L) = sqrt(E_s^2 + E_l^2) (the two errors come from different sources and
// add roughly in quadrature). The orders are fitted, not assumed, because they differ
// by scene: bench/results/accuracy_* shows the phantom limited by the spacing and the
// engine by the light. Cost model: slices (1/h) times the pixels each one touches
// (image plus light buffer plus a launch's worth). The error is per pixel RMS, so a
// pilot at 64 pixels predicts it at any image size as long as the image is not mostly
// sub-pixel detail. bench: `dtvr-bench error-target` checks the choice against the
// reference integrator.
#pragma once
#include <nlohmann/json.hpp>

#include "host/methods/render.h"
#include "host/core/scene.h"
#include "host/core/volume.h"

namespace dtvr {

// The error of one setting as a power law err(x) = err(x1) * (x / x1)^order, fitted
// from pilots at four settings x0 = 2 x1 = 4 x2 = 8 x3 (x: the spacing, or 1 / light
// resolution). The finest pilot stands in for the integral, but not blindly: with
// error images e_k of norm e3 r^(3-k) (r = 2^order) and a correlation rho between them,
//   d_k^2 = |I_k - I_3|^2 = e3^2 (r^(2(3-k)) + 1 - 2 rho r^(3-k)).
// rho is estimated as the cosine between I0 - I3 and I1 - I3 (law of cosines on the
// three RMS differences; exact for rho = 1, close while e3 is small against e1); then
// d0 / d1 fixes r and d1 gives err_1. Errors that only
// scale (rho = 1, smooth regions) make this Richardson extrapolation; slice aliasing
// gives error images whose pattern changes with the setting (rho ~ 0), where
// Richardson overestimated the head phantom's error 3x (docs/accuracy.md). The order
// is clamped to [0.3, 3].
struct PowerLaw {
  double error_at_x1 = 0, x1 = 1, order = 1, correlation = 1;
  double at(double x) const { return error_at_x1 * std::pow(x / x1, order); }
};

// From the RMS differences d0 = |I0 - I3|, d1 = |I1 - I3|, d01 = |I0 - I1| of pilots
// at x0 = 2 x1 = 4 x2 = 8 x3.
PowerLaw fit_power_law(double x1, double d0, double d1, double d01);

struct QualityChoice {
  double slice_spacing = 0;  // world units
  int light_resolution = 0;
  double predicted_rms = 0;
  bool target_met = false;  // false: no candidate meets it; the most accurate is chosen
  nlohmann::json report;    // pilot errors, fitted orders, candidates' predicted errors
};

// Runs the pilot for `scene` (resolved) on this process's devices of `options` and
// picks the settings for quality.error_target. Settings the scene fixes (a numeric
// slice_spacing, an explicit light_resolution) stay as they are and the other is
// chosen around them. Throws dtvr::Error if the pilot render fails.
QualityChoice choose_quality(const Scene& scene, const Volume& volume, const RenderOptions& options);

// What `dtvr render` and `dtvr orbit` call: when the scene has an error target, runs the
// pilot on rank 0, tells every rank the choice and writes it into `scene`; the report
// goes to `report` (may be null). Does nothing without a target.
void apply_error_target(Scene& scene, const Volume& volume, const RenderOptions& options,
                        nlohmann::json* report);

}  // namespace dtvr
