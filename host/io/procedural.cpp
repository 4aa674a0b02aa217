// Built-in generated volumes: the default scene's head phantom and simple shapes for tests
// that must not depend on data files. All are deterministic, smooth (so the trilinear
// sampling of SPEC §1 shows no staircase), and use spacing [1, 1, 1].
//
// Each is defined on the normalized cube [-1, 1]^3, with voxel (i, j, k) at
// x = 2 (i + 0.5) / nx - 1 (likewise y, z), so the shape fills any dims.
#include "host/io/procedural.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "host/core/error.h"

namespace dtvr {
namespace {

double normalized(int i, int n) { return 2.0 * (i + 0.5) / n - 1.0; }

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// An ellipsoid of the 3D Shepp–Logan head (Kak & Slaney, "Principles of Computerized
// Tomographic Imaging", table 3.2): centre, semi-axes, rotation about z, added density.
struct Ellipsoid {
  double cx, cy, cz;
  double a, b, c;
  double rotation_deg;
  double density;
};

// Kak & Slaney's geometry; their densities (2.0, -0.98, -0.02, 0.01, ...) differ by 1% and
// would be invisible on 8 bits, so these are rescaled for contrast: skull 250, brain 80,
// ventricles 30, small features 105..120.
constexpr Ellipsoid kHead[] = {
    {0.0, 0.0, 0.0, 0.69, 0.92, 0.9, 0.0, 250.0},            // skull (outer surface)
    {0.0, 0.0, 0.0, 0.6624, 0.874, 0.88, 0.0, -170.0},       // brain
    {-0.22, 0.0, -0.25, 0.41, 0.16, 0.21, 108.0, -50.0},     // right ventricle
    {0.22, 0.0, -0.25, 0.31, 0.11, 0.22, 72.0, -50.0},       // left ventricle
    {0.0, 0.35, -0.25, 0.21, 0.25, 0.5, 0.0, 25.0},
    {0.0, 0.1, -0.25, 0.046, 0.046, 0.046, 0.0, 30.0},
    {-0.08, -0.65, -0.25, 0.046, 0.023, 0.02, 0.0, 30.0},
    {0.06, -0.65, -0.25, 0.046, 0.023, 0.02, 90.0, 30.0},
    {0.06, -0.105, 0.625, 0.056, 0.04, 0.1, 90.0, 40.0},
    {0.0, 0.1, 0.625, 0.056, 0.056, 0.1, 0.0, -40.0},
};

// Half the width, in voxels, of the shell over which an ellipsoid's edge fades out.
constexpr double kEdgeHalfWidth = 1.0;

// Adds one ellipsoid with a soft edge to `field`. The indicator is replaced by a smoothstep
// of the (first-order) signed distance to the surface measured in voxels, so the edge is
// ~2 voxels wide on every axis even when dims are anisotropic. Only the ellipsoid's
// bounding box is visited, which keeps a 256^3 phantom well under a second.
void add_soft_ellipsoid(std::vector<float>& field, const glm::ivec3& dims, const Ellipsoid& e) {
  const double th = e.rotation_deg * (3.14159265358979323846 / 180.0);
  const double ct = std::cos(th), st = std::sin(th);
  const glm::dvec3 half_box(std::sqrt(e.a * e.a * ct * ct + e.b * e.b * st * st),
                            std::sqrt(e.a * e.a * st * st + e.b * e.b * ct * ct), e.c);
  const glm::dvec3 centre(e.cx, e.cy, e.cz);
  const glm::dvec3 to_voxel = glm::dvec3(dims) * 0.5;  // voxels per normalized unit
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const double margin = (kEdgeHalfWidth + 1.0) / to_voxel[a];
    lo[a] = std::max(0, int(std::floor(((centre[a] - half_box[a] - margin) + 1.0) * to_voxel[a])));
    hi[a] = std::min(dims[a] - 1, int(std::ceil(((centre[a] + half_box[a] + margin) + 1.0) * to_voxel[a])));
  }
  const double ia2 = 1.0 / (e.a * e.a), ib2 = 1.0 / (e.b * e.b), ic2 = 1.0 / (e.c * e.c);
  for (int k = lo[2]; k <= hi[2]; ++k) {
    const double z = normalized(k, dims.z) - e.cz;
    for (int j = lo[1]; j <= hi[1]; ++j) {
      const double y = normalized(j, dims.y) - e.cy;
      float* row = field.data() + (size_t(k) * dims.y + j) * dims.x;
      for (int i = lo[0]; i <= hi[0]; ++i) {
        const double x = normalized(i, dims.x) - e.cx;
        const double xr = x * ct + y * st, yr = -x * st + y * ct;  // ellipsoid frame
        const double q2 = xr * xr * ia2 + yr * yr * ib2 + z * z * ic2;
        // q = |p / axes|; grad q = g / q with g below, taken per voxel step (d/di = d/dx / to_voxel).
        const double gx = (xr * ia2 * ct - yr * ib2 * st) / to_voxel.x;
        const double gy = (xr * ia2 * st + yr * ib2 * ct) / to_voxel.y;
        const double gz = z * ic2 / to_voxel.z;
        const double g = std::sqrt(gx * gx + gy * gy + gz * gz);
        double weight = 1.0;
        if (g > 0.0) {
          const double q = std::sqrt(q2);
          const double distance = q * (q - 1.0) / g;  // (q - 1) / |grad q|, in voxels
          weight = 1.0 - smoothstep(-kEdgeHalfWidth, kEdgeHalfWidth, distance);
        }
        row[i] += float(weight * e.density);
      }
    }
  }
}

Volume make_uint8(const glm::ivec3& dims) {
  Volume v;
  v.dims = dims;
  v.type = VoxelType::UInt8;
  v.bytes.assign(v.voxel_count(), 0);
  return v;
}

Volume head_phantom(const glm::ivec3& dims) {
  std::vector<float> field(size_t(dims.x) * dims.y * dims.z, 0.0f);
  for (const Ellipsoid& e : kHead) add_soft_ellipsoid(field, dims, e);
  Volume v = make_uint8(dims);
  for (size_t n = 0; n < field.size(); ++n)
    v.bytes[n] = uint8_t(std::lround(std::clamp(double(field[n]), 0.0, 255.0)));
  return v;
}

Volume sphere(const glm::ivec3& dims) {
  // Half value (100) at radius 0.8; the fall-off spans 0.7..0.9 so it is smooth at any dims.
  Volume v = make_uint8(dims);
  size_t n = 0;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        const double r = glm::length(glm::dvec3(normalized(i, dims.x), normalized(j, dims.y),
                                                normalized(k, dims.z)));
        v.bytes[n++] = uint8_t(std::lround(200.0 * (1.0 - smoothstep(0.7, 0.9, r))));
      }
  return v;
}

Volume constant(const glm::ivec3& dims) {
  Volume v = make_uint8(dims);
  std::fill(v.bytes.begin(), v.bytes.end(), uint8_t(255));
  return v;
}

// Deterministic pseudo-random numbers in [0, 1): a 64-bit LCG (Knuth's MMIX constants),
// so the blobs are the same on every platform, unlike std::rand.
class Lcg {
 public:
  explicit Lcg(uint64_t seed) : state_(seed) {}
  double next() {
    state_ = state_ * 6364136223846793005ull + 1442695040888963407ull;
    return double(state_ >> 11) * (1.0 / 9007199254740992.0);  // top 53 bits
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * next(); }

 private:
  uint64_t state_;
};

Volume blobs(const glm::ivec3& dims) {
  constexpr int kBlobs = 12;
  Lcg rng(20240601);
  // A Gaussian is separable, so each blob is a product of three 1D profiles, tabulated once.
  std::vector<double> profile[kBlobs][3];
  double amplitude[kBlobs];
  for (int b = 0; b < kBlobs; ++b) {
    const glm::dvec3 centre(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
    const double sigma = rng.uniform(0.08, 0.22);
    amplitude[b] = rng.uniform(0.4, 1.0);
    for (int a = 0; a < 3; ++a) {
      profile[b][a].resize(size_t(dims[a]));
      for (int i = 0; i < dims[a]; ++i) {
        const double d = normalized(i, dims[a]) - centre[a];
        profile[b][a][size_t(i)] = std::exp(-d * d / (2.0 * sigma * sigma));
      }
    }
  }
  Volume v;
  v.dims = dims;
  v.type = VoxelType::Float32;
  v.bytes.resize(v.voxel_count() * sizeof(float));
  float* out = reinterpret_cast<float*>(v.bytes.data());
  size_t n = 0;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        double sum = 0.0;
        for (int b = 0; b < kBlobs; ++b)
          sum += amplitude[b] * profile[b][0][size_t(i)] * profile[b][1][size_t(j)] * profile[b][2][size_t(k)];
        // 1 - e^-sum keeps overlapping blobs smooth and inside [0, 1) at any resolution.
        out[n++] = float(1.0 - std::exp(-sum));
      }
  v.min_max(v.range_lo, v.range_hi);  // SPEC §1: non-uint8 data map their min..max
  return v;
}

using Generator = Volume (*)(const glm::ivec3&);
const std::pair<const char*, Generator> kGenerators[] = {
    {"head_phantom", head_phantom}, {"sphere", sphere}, {"constant", constant}, {"blobs", blobs}};

}  // namespace

std::vector<std::string> procedural_names() {
  std::vector<std::string> names;
  for (const auto& g : kGenerators) names.push_back(g.first);
  return names;
}

Volume make_procedural(const std::string& name, const glm::ivec3& dims) {
  const auto g = std::find_if(std::begin(kGenerators), std::end(kGenerators),
                              [&](const auto& entry) { return name == entry.first; });
  if (g == std::end(kGenerators)) {
    std::string valid;
    for (const std::string& n : procedural_names()) valid += (valid.empty() ? "" : ", ") + n;
    throw Error("volume.procedural: unknown volume '" + name + "' (valid: " + valid + ")");
  }
  const std::string dims_text =
      "[" + std::to_string(dims.x) + "," + std::to_string(dims.y) + "," + std::to_string(dims.z) + "]";
  if (dims.x < 1 || dims.y < 1 || dims.z < 1)
    throw Error("volume.dims: " + dims_text + " must all be at least 1 (procedural " + name + ")");
  // 2^30 voxels is 4 GiB of float blobs: far beyond any use, and generation would take minutes.
  if (!voxel_count_within(dims, uint64_t(1) << 30))
    throw Error("volume.dims: " + dims_text + " exceed 2^30 voxels (procedural " + name + ")");
  return g->second(dims);
}

}  // namespace dtvr
