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

// A volume of `dims` voxels of `type`, every byte 0.
Volume make_zeros(const glm::ivec3& dims, VoxelType type) {
  Volume v;
  v.dims = dims;
  v.type = type;
  v.bytes.assign(v.voxel_count() * voxel_type_size(type), 0);
  return v;
}

Volume make_uint8(const glm::ivec3& dims) { return make_zeros(dims, VoxelType::UInt8); }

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
  Volume v = make_zeros(dims, VoxelType::Float32);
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

// A CT head of the kind that defeats slicing (issue 15, item 3): tissues of constant
// Hounsfield value with sharp boundaries, partial volume only from the voxel's own
// extent (each voxel averages 3^3 point samples), bone that is nearly opaque under a
// bone TF, air cavities inside the bone, enamel denser than bone, and CT-like noise.
// Stored as uint16 HU + 1024 (the usual CT offset), so air is 24, soft tissue ~1064,
// cortical bone 2624 and enamel 3824. Pair it with an anisotropic `spacing` and dims in
// the inverse ratio (e.g. dims [128, 128, 48] at [1.5, 1.5, 4]) for thick CT slices.
struct HuEllipsoid {
  double cx, cy, cz, a, b, c;
  double hu;  // the value inside it, over whatever earlier shapes gave
};

// Shapes in painting order (later ones overwrite), face towards -y, top towards +z.
constexpr HuEllipsoid kCtHead[] = {
    {0.0, 0.0, 0.0, 0.72, 0.86, 0.88, 40.0},       // skin and soft tissue
    {0.0, 0.02, 0.08, 0.66, 0.79, 0.76, 1600.0},   // skull, outer table
    {0.0, 0.02, 0.08, 0.635, 0.765, 0.735, 700.0}, // diploe (spongy bone)
    {0.0, 0.02, 0.08, 0.615, 0.745, 0.715, 1500.0},// skull, inner table
    {0.0, 0.02, 0.08, 0.595, 0.725, 0.695, 35.0},  // brain
    {-0.12, 0.05, 0.2, 0.07, 0.26, 0.1, 8.0},      // ventricles (CSF)
    {0.12, 0.05, 0.2, 0.07, 0.26, 0.1, 8.0},
    {0.0, -0.74, 0.3, 0.16, 0.05, 0.08, -950.0},   // frontal sinus, in the bone
    {0.0, -0.66, -0.42, 0.1, 0.14, 0.14, -980.0},  // nasal cavity
    {-0.34, 0.3, -0.38, 0.08, 0.1, 0.08, -900.0},  // mastoid air cells
    {0.34, 0.3, -0.38, 0.08, 0.1, 0.08, -900.0},
};

double ct_head_hu(const glm::dvec3& p) {
  double hu = -1000.0;  // air
  for (const HuEllipsoid& e : kCtHead) {
    const glm::dvec3 q((p.x - e.cx) / e.a, (p.y - e.cy) / e.b, (p.z - e.cz) / e.c);
    if (glm::dot(q, q) <= 1.0) hu = e.hu;
  }
  // Teeth: ten small ellipsoids of enamel on an arc at the jaw, inside the soft tissue.
  for (int t = 0; t < 10; ++t) {
    const double angle = (-0.7 + 1.4 * t / 9.0);
    const glm::dvec3 c(0.36 * std::sin(angle), -0.12 - 0.36 * std::cos(angle), -0.6);
    const glm::dvec3 q((p.x - c.x) / 0.045, (p.y - c.y) / 0.045, (p.z - c.z) / 0.08);
    if (glm::dot(q, q) <= 1.0) hu = 2800.0;
  }
  return hu;
}

// Gaussian noise of standard deviation 1 for voxel n: Box-Muller on two numbers of a
// per-voxel hash, so the value does not depend on the order voxels are visited in.
double voxel_noise(uint64_t n) {
  auto mix = [](uint64_t x) {  // splitmix64's finaliser
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
  };
  const double u1 = (double(mix(2 * n) >> 11) + 1.0) * (1.0 / 9007199254740993.0);
  const double u2 = double(mix(2 * n + 1) >> 11) * (1.0 / 9007199254740992.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

Volume ct_head(const glm::ivec3& dims) {
  constexpr int kSub = 3;           // point samples per voxel and axis (partial volume)
  constexpr double kNoiseHu = 12.0; // a typical soft-tissue noise level
  Volume v = make_zeros(dims, VoxelType::UInt16);
  uint16_t* out = reinterpret_cast<uint16_t*>(v.bytes.data());
  size_t n = 0;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i, ++n) {
        double sum = 0.0;
        for (int c = 0; c < kSub * kSub * kSub; ++c) {
          const glm::dvec3 sub((c % kSub + 0.5) / kSub, (c / kSub % kSub + 0.5) / kSub, (c / (kSub * kSub) + 0.5) / kSub);
          sum += ct_head_hu(glm::dvec3(2.0 * (i + sub.x) / dims.x - 1.0, 2.0 * (j + sub.y) / dims.y - 1.0,
                                       2.0 * (k + sub.z) / dims.z - 1.0));
        }
        const double hu = sum / (kSub * kSub * kSub) + kNoiseHu * voxel_noise(n);
        out[n] = uint16_t(std::lround(std::clamp(hu + 1024.0, 0.0, 4095.0)));
      }
  v.min_max(v.range_lo, v.range_hi);  // SPEC §1: non-uint8 data map their min..max
  return v;
}

using Generator = Volume (*)(const glm::ivec3&);
const std::pair<const char*, Generator> kGenerators[] = {
    {"head_phantom", head_phantom}, {"sphere", sphere}, {"constant", constant}, {"blobs", blobs},
    {"ct_head", ct_head}};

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
