// The scattered light S_c of SPEC §2b for the reference integrator, solved on its own
// grid in double precision, independently of the slicer's light buffer.
//
// The grid is aligned with the light: two axes (a, b) across it and one (d) along the
// direction the light travels, with the same spacing h across, nodes one cell beyond
// the volume box's shadow on every side, and planes from the box's first corner the
// light meets to its last. Marching plane by plane, each step of length h_d is split
// (Strang splitting, second order):
//   R(h_d / 2)  source and absorption, integrated exactly with sigma held at the step's
//               midpoint: T' = T e^{-sigma x},  S' = S e^{-k sigma x} + albedo T f(sigma x, k),
//               f(y, k) = (e^{-k y} - e^{-y}) / (1 - k);
//   D(h_d)      sideways spread dS/dq = (s^2 sigma / 2) Lap S, by explicit five-point steps
//               whose count keeps every step's weight mu = (s^2 sigma / 2) dq / h^2 at or
//               below 1/4: each new value is then a convex combination of old ones (a
//               discrete maximum principle), so the scheme is stable and cannot overshoot,
//               and being consistent it converges (Lax) as h and h_d go to 0;
//   R(h_d / 2)  as above.
// Where sigma = 0 every operator is the identity, as SPEC §2b asks: S travels on
// unchanged. Only S is stored (3 floats a node); T at eye samples comes from the
// reference's own shadow rays.
#pragma once
#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "host/core/scene.h"
#include "host/core/volume.h"

namespace dtvr {

struct ScatteredLightOptions {
  double step = 0.0;  // grid spacing across and along the light; <= 0: 0.5 x min voxel spacing
  // The most nodes the grid may have (3 floats each); the step grows to fit. 2^27 nodes
  // are 1.5 GiB.
  size_t max_nodes = size_t(1) << 27;
};

class ScatteredLightField {
 public:
  // Solves the field for scene.light and scene.transfer_function (the scene resolved
  // against `volume`, scattering on). Throws dtvr::Error for a zero light direction.
  ScatteredLightField(const Scene& scene, const Volume& volume, const ScatteredLightOptions& opt);

  // S_rgb at world point p: trilinear between grid nodes; 0 before the light enters the
  // box, the exit value after it.
  glm::dvec3 at(const glm::dvec3& p) const;

  double step() const { return h_; }            // spacing across the light
  double plane_step() const { return h_d_; }    // spacing along it
  int max_substeps() const { return max_substeps_; }  // most spread steps of one plane
  glm::ivec3 nodes() const { return {na_, nb_, nd_ + 1}; }

 private:
  struct Plane;
  void build_grid(const Volume& volume, const ScatteredLightOptions& opt);
  void march(const Scene& scene, const Volume& volume);
  void sample_sigma(const Scene& scene, const Volume& volume, double d, std::vector<double>& sigma) const;
  void react(Plane& p, const std::vector<double>& sigma, double dq, const Scattering& s) const;
  int spread(Plane& p, const std::vector<double>& sigma, double dq, double s) const;
  void store(const Plane& p, int plane);
  glm::dvec3 world(double a, double b, double d) const { return a * e1_ + b * e2_ + d * travel_; }
  double node_value(int i, int j, int k, int c) const {
    return s_[((size_t(k) * nb_ + j) * na_ + i) * 3 + c];
  }

  glm::dvec3 travel_, e1_, e2_;  // travel = -light direction; e1, e2 across it
  double a0_ = 0, b0_ = 0, d0_ = 0;  // position of node (0, 0, 0) in grid coordinates
  double h_ = 1, h_d_ = 1;
  int na_ = 0, nb_ = 0, nd_ = 0;  // nodes across (a, b); plane steps along (nd_ + 1 planes)
  int max_substeps_ = 0;
  std::vector<float> s_;  // S_rgb of every node, plane after plane
};

}  // namespace dtvr
