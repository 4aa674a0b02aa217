#include "host/cli/job_split.h"

#include <cstdint>

#include "host/slicing/assignment.h"

namespace dtvr {

namespace {

std::vector<int> prime_factors_descending(int n) {
  std::vector<int> factors;
  for (int p = 2; p * p <= n; ++p)
    while (n % p == 0) {
      factors.insert(factors.begin(), p);
      n /= p;
    }
  if (n > 1) factors.insert(factors.begin(), n);
  return factors;
}

uint64_t voxels_of(const glm::ivec3& lo, const glm::ivec3& hi) {
  return uint64_t(hi.x - lo.x) * uint64_t(hi.y - lo.y) * uint64_t(hi.z - lo.z);
}

}  // namespace

glm::ivec3 suggest_bricks(const glm::ivec3& dims, int n) {
  glm::ivec3 counts(1);
  // Whether axis a's bricks are longer than axis b's (a tie goes to the less cut axis).
  const auto longer = [&](int a, int b) {
    const int64_t la = int64_t(dims[a]) * counts[b], lb = int64_t(dims[b]) * counts[a];
    return la > lb || (la == lb && counts[a] < counts[b]);
  };
  for (int f : prime_factors_descending(n)) {
    int best = -1;
    for (int a = 0; a < 3; ++a)
      if (int64_t(counts[a]) * f <= dims[a] && (best < 0 || longer(a, best))) best = a;
    if (best >= 0) counts[best] *= f;
  }
  return counts;
}

glm::ivec3 automatic_bricks(const Scene& scene, const glm::ivec3& dims, int workers, bool local_scattering) {
  if (scene.distribution.given) return scene.distribution.bricks;
  if (workers <= 1 || (scene.light.scattering.spreads() && !local_scattering)) return glm::ivec3(1);
  return suggest_bricks(dims, workers);
}

JobSplit split_job(const Volume& volume, const glm::ivec3& counts, int ranks) {
  JobSplit plan;
  plan.counts = counts;
  plan.bricks = make_bricks(volume, counts);
  std::vector<double> cost;
  for (const Brick& b : plan.bricks) cost.push_back(double(voxels_of(b.voxel_lo, b.voxel_hi)));
  const std::vector<int> rank_of = assign_by_speed(cost, std::vector<double>(size_t(ranks), 1.0));
  plan.ranks.resize(size_t(ranks));
  for (const Brick& b : plan.bricks) {
    RankShare& share = plan.ranks[size_t(rank_of[size_t(b.id)])];
    share.bricks.push_back(b.id);
    share.owned_voxels += voxels_of(b.voxel_lo, b.voxel_hi);
    share.device_bytes += voxels_of(b.buf_origin, b.buf_origin + b.buf_dims) * device_voxel_size(volume.type);
  }
  return plan;
}

}  // namespace dtvr
