#include "bench/micro_overhead.h"

#include <algorithm>
#include <chrono>

#include "bench/bench_kernels.h"
#include "bench/median.h"
#include "host/io/scene_file.h"
#include "host/methods/render.h"
#include "host/core/scene.h"
#include "host/cl/tuning.h"
#include "host/io/volume_io.h"

namespace dtvr {

nlohmann::json measure_launch_overhead(ClDevice& device, int size, int frames) {
  Scene scene = default_scene();
  scene.image.width = scene.image.height = size;
  const Volume volume = load_volume(scene.volume);
  resolve_scene(scene, volume);
  RenderOptions options;
  options.distributed.devices = std::to_string(device.info().index);
  render(scene, volume, options);  // warm-up: builds, first-launch compiles

  std::vector<double> frame_ms, kernel_ms;
  double launches = 0;
  for (int i = 0; i < frames; ++i) {
    const nlohmann::json s = render(scene, volume, options).stats;
    frame_ms.push_back(s["wall_ms"]["frame"].get<double>());
    double k = 0;
    for (const char* pass : {"shadow_pass", "render_pass"})
      k += s[pass]["device_ms_eye"].get<double>() + s[pass]["device_ms_light"].get<double>() +
           s[pass]["device_ms_other"].get<double>() + s[pass].value("device_ms_spread", 0.0);
    kernel_ms.push_back(k);
    // Pass 1 launches the light kernel once per slice, pass 2 the eye and light kernels
    // (the last slice only the eye kernel).
    launches = s["shadow_pass"]["slices"].get<double>() + 2.0 * s["render_pass"]["slices"].get<double>() - 1;
  }

  // Empty launches of the eye kernel's shape at this size: vector_width pixels per
  // work-item, the tuned work-group, all queued, one wait (as BrickRenderer::sweep).
  const KernelTuning t = tuning_for(device.info());
  cl::Kernel empty = bench_kernel(device, "peak.cl", "", "empty");
  cl::Buffer dummy(device.context(), CL_MEM_READ_WRITE, 4);
  empty.setArg(0, dummy);
  const int lx = std::max(1, t.local_x / t.vector_width), ly = t.local_y;
  const size_t gw = size_t((size + t.vector_width - 1) / t.vector_width + lx - 1) / lx * lx;
  const size_t gh = size_t(size + ly - 1) / ly * ly;
  const int count = int(launches);
  std::vector<double> empty_us;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < count; ++i)
      device.queue().enqueueNDRangeKernel(empty, cl::NullRange, cl::NDRange(gw, gh), cl::NDRange(lx, ly));
    device.queue().finish();
    empty_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() /
                       std::max(1, count));
  }
  const double frame = median(frame_ms), kernels = median(kernel_ms), per = median(empty_us);
  return {{"scene", "default"},
          {"size", size},
          {"frames", frames},
          {"frame_ms", frame},
          {"kernel_ms", kernels},
          {"launches", count},
          {"empty_launch_us", per},
          {"empty_launch_shape", {gw, gh, lx, ly}},
          {"host_fraction", frame > 0 ? 1.0 - kernels / frame : 0.0},
          {"empty_launch_fraction", frame > 0 ? per * count * 1e-3 / frame : 0.0},
          {"frame_ms_all", frame_ms}};
}

}  // namespace dtvr
