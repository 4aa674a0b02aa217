// SPEC §6 under mpirun (registered with CTest for 1-4 ranks by tests/mpi/CMakeLists.txt):
// every brick split, view/light pair (orthographic and perspective, 89/91 degrees,
// backlit) and compositing strategy rendered by the ranks together must match, on rank
// 0, the single-brick image rendered by rank 0 alone within 1e-4 per channel (dtvr's
// bricks have no light seam, see tests/distribution_test.cpp). Also: rank 0 as a display
// rank without bricks, bricks streamed through a device memory cap, and dense as well as
// sparse messages (comm/wire_format.h), and translucency (SPEC §2b) without spread (maps
// that compose) and with it (each brick's light swept from the volume's start).
// Every rank exits
// non-zero when any check failed anywhere. --quick (the sanitized build's registration,
// tests/mpi/CMakeLists.txt) keeps every strategy and variant but only two view/light
// cases and two splits: under ASan the full set takes longer than the CI stage has
// (docs/reliability.md, "Sanitizers").
#include <cstdio>
#include <memory>
#include <cstring>
#include <string>

#include "comm/collectives.h"
#include "host/core/error.h"
#include "comm/mpi_communicator.h"
#include "tests/test_scenes.h"

using namespace dtvr;
using namespace dtvr::testing;

// The view/light pairs on both sides of the 90-degree switch, backlit and perspective;
// --quick keeps the light past the switch and the perspective eye.
static std::vector<ViewLight> chosen_cases(bool quick) {
  std::vector<ViewLight> cases;
  for (const ViewLight& c : view_light_cases())
    if (c.name == "light at 91deg" || c.name == "perspective close" ||
        (!quick && (c.name == "light at 89deg" || c.name == "backlit")))
      cases.push_back(c);
  return cases;
}

int main(int argc, char** argv) {
  mpi_init(&argc, &argv);
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  int failures = 0, checks = 0;
  {
    std::unique_ptr<Communicator> ranks = make_mpi_communicator();
    const int me = ranks->rank(), n = ranks->size();
    try {
      Volume volume = make_procedural("blobs", {20, 18, 16});
      volume.min_max(volume.range_lo, volume.range_hi);
      const std::vector<ViewLight> cases = chosen_cases(quick);
      const std::vector<glm::ivec3> splits = quick ? std::vector<glm::ivec3>{{1, 3, 1}, {2, 2, 2}}
                                                   : std::vector<glm::ivec3>{{1, 1, 1}, {2, 1, 1}, {1, 3, 1},
                                                                             {2, 2, 1}, {2, 2, 2}, {5, 1, 1}};
      struct Variant {
        CompositeStrategy strategy;
        bool display_rank;
        size_t memory_cap;
        WireFormat wire;
      };
      // The strategies with sparse messages (the default), and once with dense ones.
      std::vector<Variant> variants;
      for (CompositeStrategy s : all_composite_strategies()) variants.push_back({s, false, 0, WireFormat::Sparse});
      variants.push_back({CompositeStrategy::ParallelPipeline, false, 0, WireFormat::Dense});
      if (n >= 2) variants.push_back({CompositeStrategy::ParallelPipeline, true, 0, WireFormat::Sparse});
      variants.push_back({CompositeStrategy::DirectSend, false, 4096, WireFormat::Sparse});

      // Each case also with translucency (SPEC §2b): without spread, whose maps compose
      // exactly across bricks, for the default strategy and the dense wire; with spread,
      // whose light each brick sweeps from the volume's start, for the default strategy.
      for (const ViewLight& vl : cases)
        for (double spread : {-1.0, 0.0, 2.0}) {
        const bool translucent = spread >= 0.0;
        Scene scene = make_case_scene(volume, vl, 40, 36);
        if (translucent) turn_on_scattering(scene, spread);
        DistributedOptions local;
        local.calibrate = false;
        Image single;
        if (me == 0) single = DistributedRenderer(nullptr, volume, {1, 1, 1}, local).render(scene, nullptr);
        for (const glm::ivec3& split : splits)
          for (size_t vi = 0; vi < variants.size(); ++vi) {
            const Variant& v = variants[vi];
            if (translucent && vi != 0 && (spread > 0.0 || v.wire != WireFormat::Dense)) continue;
            DistributedOptions o = local;
            o.strategy = v.strategy;
            o.display_rank = v.display_rank;
            o.device_memory_cap = v.memory_cap;
            o.wire = v.wire;
            DistributedRenderer renderer(ranks.get(), volume, split, o);
            const Image img = renderer.render(scene, nullptr);
            if (me != 0) continue;
            ++checks;
            const double diff = img.width == single.width ? image_difference(img, single).max_abs : 1.0;
            if (!(diff <= 1e-4)) {
              ++failures;
              std::printf("FAILED: %d ranks, %s%s, split %dx%dx%d, %s, %s wire%s%s: max difference %g\n", n,
                          vl.name.c_str(), !translucent ? "" : spread > 0.0 ? " (translucent, spread)" : " (translucent)",
                          split.x, split.y, split.z,
                          composite_strategy_name(v.strategy), wire_format_name(v.wire),
                          v.display_rank ? ", display rank" : "", v.memory_cap ? ", memory cap" : "", diff);
            }
          }
      }
    } catch (const Error& e) {
      std::fprintf(stderr, "rank %d: %s\n", me, e.what());
      ranks->abort(e.what());
    }
    int total = 0;
    for (const auto& v : allgather_values<int>(ranks.get(), {failures}, (1 << 30) + 99)) total += v[0];
    if (me == 0) std::printf("%d ranks: %d checks, %d failed\n", n, checks, total);
    failures = total;
  }
  mpi_finalize();
  return failures == 0 ? 0 : 1;
}
