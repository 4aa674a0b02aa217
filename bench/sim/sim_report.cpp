#include "bench/sim/sim_report.h"

#include <algorithm>

#include <mpi.h>
#include <simgrid/s4u/Host.hpp>

#include "kernels/dtvr_shared.h"

namespace dtvr {

namespace {

// The fields gathered per rank and frame, in this order.
constexpr int kFields = 17;
std::vector<double> fields(const SimFrameTimes& t) {
  return {t.frame_ms, t.pass1_ms, t.pass2_ms, t.pass3_ms, t.gather_ms, double(t.bytes_sent),
          double(t.pass1_bytes), double(t.pass3_bytes), double(t.pass1_messages), t.device_ms,
          double(t.composite_steps), double(t.work.eye_items), double(t.work.light_items), double(t.work.launches), t.pass2_device_ms,
          double(t.work.eye_samples), double(t.work.light_samples)};
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / double(v.size());
}

// all[r][i][k]: field k of frame i on rank r.
using Gathered = std::vector<std::vector<std::vector<double>>>;

// Field k's mean over frames, one value per rank.
std::vector<double> per_rank(const Gathered& all, int k) {
  std::vector<double> out;
  for (const auto& frames : all) {
    std::vector<double> v;
    for (const auto& f : frames) v.push_back(f[size_t(k)]);
    out.push_back(mean(v));
  }
  return out;
}

// Field k of rank 0 (frame and pass times are rank 0's, as dtvr orbit's), or its largest
// over ranks (the gather is timed where it happens: on the root).
std::vector<double> per_frame(const Gathered& all, int k, bool largest) {
  std::vector<double> out;
  for (size_t i = 0; i < all[0].size(); ++i) {
    double v = all[0][i][size_t(k)];
    for (const auto& frames : all)
      if (largest) v = std::max(v, frames[i][size_t(k)]);
    out.push_back(v);
  }
  return out;
}

// Field k of every frame, summed over the ranks (the counts of the whole frame).
std::vector<double> per_frame_sum(const Gathered& all, int k) {
  std::vector<double> out(all[0].size(), 0.0);
  for (const auto& frames : all)
    for (size_t i = 0; i < frames.size(); ++i) out[i] += frames[i][size_t(k)];
  return out;
}

nlohmann::json summary(CompositeStrategy strategy, const Gathered& all) {
  const std::vector<double> frame = per_frame(all, 0, false);
  nlohmann::json j = {{"strategy", composite_strategy_name(strategy)},
                      {"frame_ms", mean(frame)},
                      {"pass1_ms", mean(per_frame(all, 1, false))},
                      {"pass2_ms", mean(per_frame(all, 2, false))},
                      {"pass3_ms", mean(per_frame(all, 3, false))},
                      {"gather_ms", mean(per_frame(all, 4, true))},
                      {"frame_ms_per_frame", frame},
                      {"pass1_ms_per_frame", per_frame(all, 1, false)},
                      {"pass2_ms_per_frame", per_frame(all, 2, false)},
                      {"pass3_ms_per_frame", per_frame(all, 3, false)},
                      {"bytes_per_rank", per_rank(all, 5)},
                      {"pass1_bytes_per_rank", per_rank(all, 6)},
                      {"pass3_bytes_per_rank", per_rank(all, 7)},
                      {"pass1_messages_per_rank", per_rank(all, 8)},
                      {"device_ms_per_rank", per_rank(all, 9)},
                      {"composite_steps_per_rank", per_rank(all, 10)},
                      {"eye_items_per_rank", per_rank(all, 11)},
                      {"light_items_per_rank", per_rank(all, 12)},
                      {"launches_per_rank", per_rank(all, 13)},
                      {"pass2_device_ms_per_rank", per_rank(all, 14)},
                      {"eye_samples_per_rank", per_rank(all, 15)},
                      {"light_samples_per_rank", per_rank(all, 16)},
                      {"eye_samples_per_frame", per_frame_sum(all, 15)},
                      {"light_samples_per_frame", per_frame_sum(all, 16)},
                      {"eye_items_per_frame", per_frame_sum(all, 11)},
                      {"light_items_per_frame", per_frame_sum(all, 12)}};
  return j;
}

}  // namespace

nlohmann::json strategy_report(CompositeStrategy strategy, const std::vector<SimFrameTimes>& frames) {
  int rank = 0, n = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  std::vector<double> mine;
  for (const SimFrameTimes& t : frames) {
    const std::vector<double> v = fields(t);
    mine.insert(mine.end(), v.begin(), v.end());
  }
  std::vector<double> all(rank == 0 ? mine.size() * size_t(n) : 0);
  MPI_Gather(mine.data(), int(mine.size()), MPI_DOUBLE, all.data(), int(mine.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (rank != 0) return nlohmann::json::object();
  Gathered g(size_t(n), std::vector<std::vector<double>>(frames.size()));
  for (size_t r = 0; r < size_t(n); ++r)
    for (size_t i = 0; i < frames.size(); ++i)
      g[r][i].assign(all.begin() + long((r * frames.size() + i) * kFields),
                     all.begin() + long((r * frames.size() + i + 1) * kFields));
  return summary(strategy, g);
}

nlohmann::json sim_report(const SimJob& job, int ranks, const DeviceModel& device, const nlohmann::json& results) {
  const SimOptions& o = job.options;
  const glm::ivec3 counts = job.bricks.empty() ? glm::ivec3(0) : job.bricks.back().index + 1;
  return {{"tool", "dtvr-sim"},
          {"ranks", ranks},
          {"host_of_rank0", simgrid::s4u::Host::current()->get_name()},
          {"scene", o.scene_path.empty() ? "default" : o.scene_path},
          {"image", {job.scene.image.width, job.scene.image.height}},
          {"volume_dims", {job.volume.dims.x, job.volume.dims.y, job.volume.dims.z}},
          {"stand_in_volume", !job.volume.resident()},
          {"bricks", {counts.x, counts.y, counts.z}},
          {"light_resolution", job.scene.quality.light_resolution},
          {"maps_per_sweep", o.maps_per_sweep > 0 ? o.maps_per_sweep : DTVR_MAX_RECEIVERS},
          {"wire", wire_format_name(o.wire)},
          {"frames", o.frames},
          {"device_model", {{"eye_items_per_s", device.eye_items_per_s},
                            {"light_items_per_s", device.light_items_per_s},
                            {"launch_us", 1e6 * device.launch_s},
                            {"eye_samples_per_s", device.eye_samples_per_s},
                            {"light_samples_per_s", device.light_samples_per_s}}},
          {"results", results}};
}

}  // namespace dtvr
