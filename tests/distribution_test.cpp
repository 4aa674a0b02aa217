// SPEC §6 in one process: any brick split, on one or two devices and with every
// compositing strategy, renders the single-brick image. SPEC §6 allows differences
// where light lookups straddle a brick boundary in light space; dtvr removes them (each
// brick sweeps the light over its box grown by two texels, and each shadow map stops
// where a texel's ray enters the receiver's grown box), so the tests ask for 1e-4
// everywhere, with and without shadows, and for the RMS error against the integral not
// to rise by more than 5%. (The same checks under mpirun: tests/mpi_render_main.cpp.)
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>

#include "host/cl/cl_runtime.h"
#include "host/slicing/assignment.h"
#include "host/slicing/brick.h"
#include "host/slicing/frame_plan.h"
#include "host/slicing/frame_setup.h"
#include "tests/test_scenes.h"

using namespace dtvr;
using namespace dtvr::testing;

namespace {

const std::vector<glm::ivec3> kSplits = {{1, 1, 1}, {2, 1, 1}, {1, 3, 1}, {2, 2, 1}, {2, 2, 2}, {5, 1, 1}};

Volume test_volume() {
  Volume v = make_procedural("blobs", {20, 18, 16});
  v.min_max(v.range_lo, v.range_hi);
  return v;
}

Image render_split(Scene s, const Volume& v, const glm::ivec3& split, CompositeStrategy strategy,
                   const std::string& devices = "", bool calibrate = false) {
  s.distribution.bricks = split;
  RenderOptions o;
  o.distributed.devices = devices;
  o.distributed.strategy = strategy;
  o.distributed.calibrate = calibrate;
  return render(s, v, o).image;
}

std::vector<ViewLight> distribution_cases() {
  std::vector<ViewLight> all = view_light_cases(), out;
  for (const ViewLight& c : all)
    if (c.name == "side light 60deg" || c.name == "light at 89deg" || c.name == "light at 91deg" ||
        c.name == "backlit" || c.name == "octant -x-y-z" || c.name == "perspective close")
      out.push_back(c);
  return out;
}

// Runs every split and strategy for the given devices and checks SPEC §6.
void check_spec6(const std::string& devices) {
  const Volume volume = test_volume();
  ReferenceOptions ro;
  ro.eye_step = ro.light_step = 0.2;
  for (const ViewLight& vl : distribution_cases()) {
    Scene lit = make_case_scene(volume, vl, 40, 36);
    Scene unlit = lit;
    unlit.light.ambient = 1.0;
    const Image single_lit = render_split(lit, volume, {1, 1, 1}, CompositeStrategy::ParallelPipeline);
    const Image single_unlit = render_split(unlit, volume, {1, 1, 1}, CompositeStrategy::ParallelPipeline);
    const double base_error = image_difference(single_lit, render_reference(lit, volume, ro)).rms;
    const Image ref = render_reference(lit, volume, ro);
    for (const glm::ivec3& split : kSplits)
      for (CompositeStrategy strategy : all_composite_strategies()) {
        INFO(vl.name << ", split " << split.x << "x" << split.y << "x" << split.z << ", "
                     << composite_strategy_name(strategy) << ", devices '" << devices << "'");
        const Image u = render_split(unlit, volume, split, strategy, devices);
        CHECK(image_difference(u, single_unlit).max_abs <= 1e-4);
        const Image l = render_split(lit, volume, split, strategy, devices);
        const double error = image_difference(l, ref).rms;
        CHECK(error <= 1.05 * base_error);
        CHECK(image_difference(l, single_lit).max_abs <= 1e-4);
      }
  }
}

}  // namespace

TEST_CASE("bricks: every split and strategy renders the single-brick image (SPEC 6)", "[device][distribution]") {
  check_spec6("");
}

TEST_CASE("bricks: more than 16 bricks composite by allgathered headers and a tree gather, seam-free", "[device][distribution]") {
  // Beyond 16 participants compositing changes its header round, direct send's pieces
  // and the gather (comm/compositing.cpp); 18 bricks in one process take those paths.
  const Volume volume = test_volume();
  const Scene s = make_case_scene(volume, distribution_cases()[0], 40, 36);
  const Image single = render_split(s, volume, {1, 1, 1}, CompositeStrategy::ParallelPipeline);
  for (CompositeStrategy strategy : all_composite_strategies()) {
    INFO(composite_strategy_name(strategy));
    CHECK(image_difference(render_split(s, volume, {3, 3, 2}, strategy), single).max_abs <= 1e-4);
  }
}

TEST_CASE("bricks: no seam at any light resolution, however coarse", "[device][distribution]") {
  const Volume volume = test_volume();
  for (const ViewLight& vl : distribution_cases()) {
    Scene s = make_case_scene(volume, vl, 48, 48);
    for (int res : {8, 32, 128}) {
      s.quality.light_resolution = res;
      const Image one = render_split(s, volume, {1, 1, 1}, CompositeStrategy::ParallelPipeline);
      const Image split = render_split(s, volume, {2, 2, 2}, CompositeStrategy::ParallelPipeline);
      INFO(vl.name << ", light resolution " << res);
      CHECK(image_difference(one, split).max_abs <= 1e-4);
    }
  }
}

TEST_CASE("bricks: early termination keeps splits within the thresholds", "[device][distribution]") {
  const Volume volume = test_volume();
  Scene s = make_case_scene(volume, view_light_cases()[1], 40, 40);
  s.quality.early_termination = true;
  s.light.ambient = 1.0;
  const Image one = render_split(s, volume, {1, 1, 1}, CompositeStrategy::ParallelPipeline);
  for (const glm::ivec3& split : kSplits)
    CHECK(image_difference(one, render_split(s, volume, split, CompositeStrategy::DirectSend)).max_abs <= 0.0011);
}

// Run by CTest with POCL_DEVICES="basic pthread" (tests/CMakeLists.txt): two devices of
// different speeds in one process.
TEST_CASE("bricks on two devices of different speeds (SPEC 6, load balance)", "[.two-devices]") {
  REQUIRE(list_devices().size() >= 2);
  check_spec6("0,1");
  // Calibrated mapping: the faster device gets more bricks.
  const Volume volume = make_procedural("blobs", {64, 64, 64});
  Scene s = make_case_scene(volume, view_light_cases()[1], 64, 64);
  RenderOptions o;
  o.distributed.devices = "0,1";
  s.distribution.bricks = {4, 2, 2};
  const RenderResult r = render(s, volume, o);
  const auto& workers = r.stats["workers"];
  REQUIRE(workers.size() == 2);
  const double s0 = workers[0]["speed"].get<double>(), s1 = workers[1]["speed"].get<double>();
  const int fast = s0 > s1 ? 0 : 1, slow = 1 - fast;
  WARN("device speeds " << s0 << " and " << s1 << "; bricks " << workers[0]["bricks"] << " and "
                        << workers[1]["bricks"]);
  // The speeds are measured, so they depend on what else the machine runs (CTest runs
  // this test alone for that reason). Where they differ clearly, as basic (one thread)
  // and pthread (two) do on an idle 2-core machine, the faster must get more bricks.
  if (std::max(s0, s1) > 1.25 * std::min(s0, s1))
    CHECK(workers[fast]["bricks"].get<int>() > workers[slow]["bricks"].get<int>());
  CHECK(workers[0]["bricks"].get<int>() + workers[1]["bricks"].get<int>() == 16);
  // Whatever the speeds measured, the renderer used exactly the placement they imply.
  const std::vector<int> expected = assign_by_speed(brick_costs(make_bricks(volume, s.distribution.bricks)), {s0, s1});
  CHECK(r.stats["worker_of_brick"].get<std::vector<int>>() == expected);
  for (int w = 0; w < 2; ++w)
    CHECK(workers[w]["bricks"].get<int>() == int(std::count(expected.begin(), expected.end(), w)));
}

TEST_CASE("bricks stream through a device memory cap smaller than the volume", "[device][distribution]") {
  const Volume volume = test_volume();
  Scene s = make_case_scene(volume, view_light_cases()[1], 40, 40);
  s.distribution.bricks = {2, 2, 2};
  RenderOptions o;
  o.distributed.calibrate = false;
  const RenderResult all = render(s, volume, o);
  const size_t cap = volume.voxel_count() * 4 / 4;  // a quarter of the volume
  o.distributed.device_memory_cap = cap;
  const RenderResult streamed = render(s, volume, o);
  CHECK(image_difference(all.image, streamed.image).max_abs == 0.0);
  // What was resident, measured on the bricks' buffers: uncapped, every brick goes up
  // once and together they exceed the cap; capped, no device holds more than the cap at
  // once, so some brick that pass 1 released goes up again in pass 2.
  const int bricks = 8 - streamed.stats["bricks_skipped"].get<int>();
  const auto& uncapped = all.stats["device_memory"], capped = streamed.stats["device_memory"];
  REQUIRE(capped.size() == 1);
  CHECK(uncapped[0]["uploads"].get<int>() == bricks);
  CHECK(uncapped[0]["peak_resident_bytes"].get<size_t>() > cap);
  CHECK(capped[0]["cap_bytes"].get<size_t>() == cap);
  CHECK(capped[0]["peak_resident_bytes"].get<size_t>() <= cap);
  CHECK(capped[0]["peak_resident_bytes"].get<size_t>() > 0);
  CHECK(capped[0]["uploads"].get<int>() > bricks);
}

// Issue #14: a device out of memory. Without a cap from the user the device's own memory
// caps the voxels it holds (voxel_budget_bytes), so a volume larger than a GPU streams
// through it as under --device-memory-mb (the test above); a brick that cannot be one
// buffer on the device is an error that names it and says what helps.
TEST_CASE("a device's own memory caps its bricks, and a brick over its largest buffer is a clear error",
          "[device][distribution]") {
  DeviceInfo small;
  small.name = "small device";
  small.global_mem = 64ull << 20;
  small.max_alloc = 16ull << 20;
  CHECK(voxel_budget_bytes(small) == 48ull << 20);
  CHECK_NOTHROW(check_brick_allocation(small, 3, 16ull << 20));
  try {
    check_brick_allocation(small, 3, (16ull << 20) + 1);
    FAIL("no error for a brick over the device's largest buffer");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "brick 3 needs 17 MiB in one buffer, more than small device allocates at once (16 MiB); "
          "split the volume into more bricks (--bricks)");
  }
  // The renderer applies the device's budget when the user gives no cap, and the
  // user's cap when it is tighter.
  const Volume volume = test_volume();
  Scene s = make_case_scene(volume, view_light_cases()[1], 24, 24);
  s.distribution.bricks = {2, 1, 1};
  RenderOptions o;
  o.distributed.calibrate = false;
  const RenderResult r = render(s, volume, o);
  const DeviceInfo device = select_device("");
  CHECK(r.stats["device_memory"][0]["cap_bytes"].get<size_t>() == voxel_budget_bytes(device));
  o.distributed.device_memory_cap = 1 << 20;
  CHECK(render(s, volume, o).stats["device_memory"][0]["cap_bytes"].get<size_t>() == size_t(1) << 20);
}

// Issue "model no more than a scene needs": a brick whose value range the TF hides takes
// part in no pass, and the image is the same.
TEST_CASE("bricks the transfer function hides are skipped in every pass", "[device][distribution]") {
  Volume volume = make_procedural("blobs", {24, 20, 16});
  volume.min_max(volume.range_lo, volume.range_hi);
  // Empty the +x half: its bricks hold only zeros, which the TF maps to opacity 0.
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 12; i < 24; ++i) {
        const float zero = 0.0f;
        std::memcpy(&volume.bytes[((size_t(k) * 20 + j) * 24 + i) * 4], &zero, 4);
      }
  volume.range_lo = 0;
  for (const ViewLight& vl : distribution_cases()) {
    Scene s = make_case_scene(volume, vl, 40, 36);
    s.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.05, 1, 1, 1, 0.0}, {1.0, 1, 0.8, 0.5, 0.3}};
    const Image one = render_split(s, volume, {1, 1, 1}, CompositeStrategy::ParallelPipeline);
    s.distribution.bricks = {4, 2, 1};
    RenderOptions o;
    o.distributed.calibrate = false;
    const RenderResult r = render(s, volume, o);
    INFO(vl.name);
    // Bricks x in [18, 24) are empty; those at [12, 18) read the non-empty ghost voxel 11.
    CHECK(r.stats["bricks_skipped"].get<int>() == 2);
    CHECK(image_difference(one, r.image).max_abs <= 1e-4);
  }
  // A TF that hides everything: every brick is skipped and the image is empty.
  Scene s = make_case_scene(volume, distribution_cases()[0], 16, 16);
  s.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {1.0, 1, 1, 1, 0.0}};
  s.distribution.bricks = {2, 2, 1};
  const RenderResult r = render(s, volume, RenderOptions{});
  CHECK(r.stats["bricks_skipped"].get<int>() == 4);
  for (float v : r.image.rgba) REQUIRE(v == 0.0f);
}

TEST_CASE("bricks: sparse wire formats send what is visible, and sparse is lossless", "[device][distribution][wire]") {
  // Blobs in the -x half only: the +x bricks' framelets and maps are mostly empty.
  Volume volume = make_procedural("blobs", {24, 20, 16});
  volume.min_max(volume.range_lo, volume.range_hi);
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 10; i < 24; ++i) {
        const float zero = 0.0f;
        std::memcpy(&volume.bytes[((size_t(k) * 20 + j) * 24 + i) * 4], &zero, 4);
      }
  volume.range_lo = 0;
  Scene s = make_case_scene(volume, distribution_cases()[0], 48, 40);
  s.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.05, 1, 1, 1, 0.0}, {1.0, 1, 0.8, 0.5, 0.3}};
  s.distribution.bricks = {2, 2, 2};
  auto run = [&](WireFormat w) {
    RenderOptions o;
    o.distributed.calibrate = false;
    o.distributed.wire = w;
    return render(s, volume, o);
  };
  const RenderResult dense = run(WireFormat::Dense), sparse = run(WireFormat::Sparse),
                     half = run(WireFormat::Sparse16);
  CHECK(image_difference(dense.image, sparse.image).max_abs == 0.0);
  const double half_error = image_difference(dense.image, half.image).max_abs;
  CHECK(half_error > 0.0);
  CHECK(half_error <= 2e-3);  // half rounding of a few maps and pieces
  auto bytes = [](const RenderResult& r, const char* key) { return r.stats[key].get<double>(); };
  for (const char* key : {"composite_bytes_sent_here", "shadow_map_bytes_sent_here"}) {
    INFO(key << ": dense " << bytes(dense, key) << ", sparse " << bytes(sparse, key) << ", half "
              << bytes(half, key));
    CHECK(bytes(dense, key) > 0);
    CHECK(bytes(sparse, key) < 0.7 * bytes(dense, key));
    CHECK(bytes(half, key) < bytes(sparse, key));
  }
  CHECK(sparse.stats["wire"] == "sparse");
}

// Pass 1 sweeps each brick once, however many bricks it shades (issue #15): each
// receiver's map is a plane of that one sweep. With the light along the 2x2x1 split's
// diagonal the first brick shades the three others (and its neighbours, whose grown
// light boxes reach into it, shade it), so one sweep per receiver would be more sweeps
// than bricks; with early termination off the image is within float rounding (1e-5)
// of the single brick.
TEST_CASE("bricks: pass 1 sweeps each brick once for all the bricks it shades", "[device][distribution]") {
  const Volume volume = test_volume();
  Scene s = make_scene(volume, {0.2, 0.3, 1.0}, {1.0, 1.0, 0.4});
  s.quality.early_termination = false;
  s.image.width = s.image.height = 40;
  resolve_scene(s, volume);
  RenderOptions o;
  o.distributed.calibrate = false;
  const Image single = render_split(s, volume, {1, 1, 1}, CompositeStrategy::DirectSend);
  s.distribution.bricks = {2, 2, 1};
  const RenderResult split = render(s, volume, o);
  const std::vector<Brick> bricks = make_bricks(volume, s.distribution.bricks);
  const FramePlan plan = make_frame_plan(make_frame_setup(s, volume), bricks, std::vector<char>(4, 1),
                                         BrickPlacement{{0, 0, 0, 0}, {0}});
  int senders = 0, sends = 0;
  for (const BrickPlan& b : plan.bricks) {
    senders += !b.sends.empty();
    sends += int(b.sends.size());
  }
  INFO(senders << " bricks send " << sends << " maps");
  REQUIRE(sends >= senders + 2);  // bricks that shade several: a sweep per receiver would be more sweeps
  CHECK(split.stats["shadow_pass"]["sweeps"].get<int>() == senders);
  CHECK(split.stats["render_pass"]["sweeps"].get<int>() == 4);
  CHECK(image_difference(split.image, single).max_abs <= 1e-5);
}

// Pass 1 sweeps only the part of a brick from which light can still reach its receivers'
// boxes (BrickRendererOptions::clip_pass1): with the light along +x over a 2x1x1 split,
// the second brick's map for the first (whose grown box reaches back into it) needs only
// a thin slab of it. The maps, and so the image, must not change by a bit, and the light
// kernel's work-items must fall.
TEST_CASE("bricks: pass 1 sweeps only where light can still reach the receivers", "[device][distribution]") {
  const Volume volume = test_volume();
  for (const bool preintegrated : {false, true}) {
    Scene s = make_scene(volume, {0.2, 0.3, 1.0}, {-1.0, -0.3, -0.2});
    s.quality.preintegrated = preintegrated;
    s.image.width = s.image.height = 40;
    s.distribution.bricks = {2, 1, 1};
    resolve_scene(s, volume);
    RenderOptions o;
    o.distributed.calibrate = false;
    const RenderResult clipped = render(s, volume, o);
    o.distributed.brick.clip_pass1 = false;
    const RenderResult whole = render(s, volume, o);
    INFO("preintegrated " << preintegrated);
    REQUIRE(clipped.image.rgba.size() == whole.image.rgba.size());
    CHECK(std::memcmp(clipped.image.rgba.data(), whole.image.rgba.data(), whole.image.rgba.size() * 4) == 0);
    CHECK(clipped.stats["shadow_map_bytes_sent_here"] == whole.stats["shadow_map_bytes_sent_here"]);
    const double items = clipped.stats["shadow_pass"]["light_work_items"].get<double>();
    const double before = whole.stats["shadow_pass"]["light_work_items"].get<double>();
    INFO("pass-1 light work-items " << items << " against " << before);
    CHECK(items < 0.8 * before);
  }
}
