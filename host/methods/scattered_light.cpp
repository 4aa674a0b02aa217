#include "host/methods/scattered_light.h"

#include <algorithm>
#include <cmath>

#include "host/core/error.h"

namespace dtvr {

// The light state of one plane: T and S_rgb at every node, in double precision.
struct ScatteredLightField::Plane {
  std::vector<double> T;
  std::vector<double> S[3];
  explicit Plane(size_t n) : T(n, 1.0) {
    for (auto& s : S) s.assign(n, 0.0);
  }
};

namespace {

// (e^{-k y} - e^{-y}) / (1 - k) for y >= 0, k in [0, 1], without cancellation near k = 1:
// e^{-k y} * y * phi((1 - k) y) with phi(z) = (1 - e^{-z}) / z.
double scattered_fraction(double y, double k) {
  const double z = (1.0 - k) * y;
  const double phi = z < 1e-12 ? 1.0 - 0.5 * z : -std::expm1(-z) / z;
  return std::exp(-k * y) * y * phi;
}

// A unit vector across `n`: the cross product with the axis least aligned with it.
glm::dvec3 any_perpendicular(const glm::dvec3& n) {
  const glm::dvec3 a = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return glm::normalize(glm::cross(n, a));
}

}  // namespace

ScatteredLightField::ScatteredLightField(const Scene& scene, const Volume& volume,
                                         const ScatteredLightOptions& opt) {
  const double len = glm::length(scene.light.direction);
  if (!(len > 0.0)) throw Error("light.direction: must not be the zero vector");
  travel_ = -scene.light.direction / len;
  e1_ = any_perpendicular(travel_);
  e2_ = glm::cross(travel_, e1_);
  build_grid(volume, opt);
  march(scene, volume);
}

void ScatteredLightField::build_grid(const Volume& volume, const ScatteredLightOptions& opt) {
  const glm::dvec3 half = volume.extent() * 0.5;
  glm::dvec3 lo(1e300), hi(-1e300);  // the box's extent in (a, b, d)
  for (int corner = 0; corner < 8; ++corner) {
    const glm::dvec3 p((corner & 1) ? half.x : -half.x, (corner & 2) ? half.y : -half.y,
                       (corner & 4) ? half.z : -half.z);
    const glm::dvec3 g(glm::dot(p, e1_), glm::dot(p, e2_), glm::dot(p, travel_));
    lo = glm::min(lo, g);
    hi = glm::max(hi, g);
  }
  const glm::dvec3 s = volume.spacing;
  h_ = opt.step > 0.0 ? opt.step : 0.5 * std::min({s.x, s.y, s.z});
  for (;;) {  // grow the step until the grid fits max_nodes
    na_ = int(std::ceil((hi.x - lo.x) / h_)) + 3;  // one margin node each side
    nb_ = int(std::ceil((hi.y - lo.y) / h_)) + 3;
    nd_ = std::max(1, int(std::ceil((hi.z - lo.z) / h_)));
    if (double(na_) * nb_ * (nd_ + 1) <= double(opt.max_nodes)) break;
    h_ *= 1.25;
  }
  h_d_ = (hi.z - lo.z) / nd_;
  // Centre the nodes over the box's shadow; planes start where the light enters the box.
  a0_ = 0.5 * (lo.x + hi.x) - 0.5 * (na_ - 1) * h_;
  b0_ = 0.5 * (lo.y + hi.y) - 0.5 * (nb_ - 1) * h_;
  d0_ = lo.z;
  s_.assign(size_t(na_) * nb_ * (nd_ + 1) * 3, 0.0f);
}

void ScatteredLightField::sample_sigma(const Scene& scene, const Volume& volume, double d,
                                       std::vector<double>& sigma) const {
  const TransferFunction& tf = scene.transfer_function;
  for (int j = 0; j < nb_; ++j)
    for (int i = 0; i < na_; ++i) {
      const glm::dvec3 p = world(a0_ + i * h_, b0_ + j * h_, d);
      sigma[size_t(j) * na_ + i] =
          volume.inside(p) ? tf.sigma(volume.to_tf_coordinate(volume.sample(p))) : 0.0;
    }
}

void ScatteredLightField::react(Plane& p, const std::vector<double>& sigma, double dq,
                                const Scattering& s) const {
  for (size_t n = 0; n < sigma.size(); ++n) {
    if (sigma[n] <= 0.0) continue;
    const double y = sigma[n] * dq;  // optical depth of the half step
    for (int c = 0; c < 3; ++c) {
      const double k = s.indirect_attenuation[c];
      p.S[c][n] = p.S[c][n] * std::exp(-k * y) + s.albedo * p.T[n] * scattered_fraction(y, k);
    }
    p.T[n] *= std::exp(-y);
  }
}

int ScatteredLightField::spread(Plane& p, const std::vector<double>& sigma, double dq, double s) const {
  const double sigma_max = *std::max_element(sigma.begin(), sigma.end());
  if (s <= 0.0 || sigma_max <= 0.0) return 0;
  const double weight = 0.5 * s * s * dq / (h_ * h_);  // mu per unit of sigma, whole step
  const int steps = std::max(1, int(std::ceil(weight * sigma_max / 0.25)));
  std::vector<double> old;
  for (int c = 0; c < 3; ++c)
    for (int step = 0; step < steps; ++step) {
      old = p.S[c];
      // Margin nodes lie outside the box (sigma 0), so interior updates never reach past
      // the grid and the margin itself stays unchanged.
      for (int j = 1; j + 1 < nb_; ++j)
        for (int i = 1; i + 1 < na_; ++i) {
          const size_t n = size_t(j) * na_ + i;
          if (sigma[n] <= 0.0) continue;
          const double mu = weight * sigma[n] / steps;
          p.S[c][n] = old[n] + mu * (old[n - 1] + old[n + 1] + old[n - na_] + old[n + na_] - 4.0 * old[n]);
        }
    }
  return steps;
}

void ScatteredLightField::store(const Plane& p, int plane) {
  float* out = &s_[size_t(plane) * nb_ * na_ * 3];
  for (size_t n = 0; n < p.T.size(); ++n)
    for (int c = 0; c < 3; ++c) out[n * 3 + c] = float(p.S[c][n]);
}

void ScatteredLightField::march(const Scene& scene, const Volume& volume) {
  const Scattering& s = scene.light.scattering;
  Plane plane(size_t(na_) * nb_);
  std::vector<double> sigma(plane.T.size());
  store(plane, 0);
  for (int k = 0; k < nd_; ++k) {
    sample_sigma(scene, volume, d0_ + (k + 0.5) * h_d_, sigma);
    react(plane, sigma, 0.5 * h_d_, s);
    max_substeps_ = std::max(max_substeps_, spread(plane, sigma, h_d_, s.spread));
    react(plane, sigma, 0.5 * h_d_, s);
    store(plane, k + 1);
  }
}

glm::dvec3 ScatteredLightField::at(const glm::dvec3& p) const {
  const double fa = std::clamp((glm::dot(p, e1_) - a0_) / h_, 0.0, double(na_ - 1));
  const double fb = std::clamp((glm::dot(p, e2_) - b0_) / h_, 0.0, double(nb_ - 1));
  const double fd = std::clamp((glm::dot(p, travel_) - d0_) / h_d_, 0.0, double(nd_));
  const int i = std::min(int(fa), na_ - 2), j = std::min(int(fb), nb_ - 2), k = std::min(int(fd), nd_ - 1);
  const double u = fa - i, v = fb - j, w = fd - k;
  glm::dvec3 out(0.0);
  for (int c = 0; c < 3; ++c) {
    auto lerp_ab = [&](int kk) {
      const double x0 = node_value(i, j, kk, c) * (1 - u) + node_value(i + 1, j, kk, c) * u;
      const double x1 = node_value(i, j + 1, kk, c) * (1 - u) + node_value(i + 1, j + 1, kk, c) * u;
      return x0 * (1 - v) + x1 * v;
    };
    out[c] = lerp_ab(k) * (1 - w) + lerp_ab(k + 1) * w;
  }
  return out;
}

}  // namespace dtvr
