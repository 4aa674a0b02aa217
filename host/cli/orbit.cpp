#include "host/cli/orbit.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include "comm/collectives.h"
#include "host/core/error.h"
#include "host/core/process_stats.h"

namespace dtvr {
namespace {

constexpr int kProcessTag = (1 << 30) + 31;  // +30 is the viewer's command tag
constexpr size_t kProcessValues = 3;  // resident bytes, peak resident bytes, open descriptors
// Per rank: ms it worked in passes 1 and 2 (then waited), CPU ms in passes 1, 2 and 3.
constexpr size_t kBusyValues = 5;

// This rank's process statistics (host/core/process_stats.h), then every rank's, gathered
// on every rank: kProcessValues a rank, rank by rank.
std::vector<int64_t> process_values(Communicator* ranks, size_t rank_count) {
  const std::vector<int64_t> mine = {int64_t(resident_bytes()), int64_t(peak_resident_bytes()),
                                     int64_t(open_fd_count())};
  std::vector<int64_t> all;
  for (const std::vector<int64_t>& v : allgather_values<int64_t>(ranks, mine, kProcessTag)) {
    if (v.size() != kProcessValues) throw Error("process statistics message has a bad size");
    all.insert(all.end(), v.begin(), v.end());
  }
  if (all.size() != rank_count * kProcessValues) throw Error("process statistics: a rank is missing");
  return all;
}

// One frame of the orbit, kept as numbers in memory reserved before the first frame: as
// JSON the rows cost 1.4 KB a frame (2.3 KB on 4 ranks), a growth that a soak run reads
// as a leak (tests/orbit_memory_test.cpp).
struct FrameRow {
  double frame_ms, shadow_ms, render_ms, composite_ms, bytes_sent;
  bool front_to_back;
};

FrameRow frame_row(const nlohmann::json& st) {
  double bytes = 0;
  for (const auto& r : st["bytes_sent_per_rank"]) bytes += r["bytes_sent"].get<double>();
  return {st["wall_ms"]["frame"], st["wall_ms"]["shadow_pass"], st["wall_ms"]["render_pass"],
          st["wall_ms"]["composite_pass"], bytes, st["front_to_back"]};
}

// The frame's per-rank busy times (DistributedRenderer's stats), kBusyValues a rank.
void append_busy(const nlohmann::json& st, std::vector<double>& busy) {
  for (const auto& r : st["bytes_sent_per_rank"])
    busy.insert(busy.end(), {r["busy_ms"]["shadow_pass"].get<double>(), r["busy_ms"]["render_pass"].get<double>(),
                             r["cpu_ms"]["shadow_pass"].get<double>(), r["cpu_ms"]["render_pass"].get<double>(),
                             r["cpu_ms"]["composite_pass"].get<double>()});
}

nlohmann::json busy_json(const double* v, size_t rank_count) {
  nlohmann::json out = nlohmann::json::array();
  for (size_t r = 0; r < rank_count; ++r, v += kBusyValues)
    out.push_back({{"rank", r}, {"shadow_pass", v[0]}, {"render_pass", v[1]},
                   {"cpu_ms", {{"shadow_pass", v[2]}, {"render_pass", v[3]}, {"composite_pass", v[4]}}}});
  return out;
}

nlohmann::json process_json(const int64_t* v, size_t rank_count) {
  nlohmann::json out = nlohmann::json::array();
  for (size_t r = 0; r < rank_count; ++r, v += kProcessValues)
    out.push_back({{"rank", r}, {"resident_bytes", v[0]}, {"peak_resident_bytes", v[1]}, {"open_fds", v[2]}});
  return out;
}

// What the orbit keeps of each frame, in memory reserved before the first.
struct OrbitRecord {
  std::vector<FrameRow> rows;
  std::vector<int64_t> process;  // kProcessValues per rank per frame
  std::vector<double> busy;      // kBusyValues per rank per frame
};

nlohmann::json rows_json(const OrbitRecord& record, size_t rank_count) {
  const std::vector<FrameRow>& rows = record.rows;
  nlohmann::json out = nlohmann::json::array();
  for (size_t i = 0; i < rows.size(); ++i) {
    const FrameRow& f = rows[i];
    out.push_back({{"frame", i}, {"frame_ms", f.frame_ms}, {"shadow_ms", f.shadow_ms},
                   {"render_ms", f.render_ms}, {"composite_ms", f.composite_ms}, {"bytes_sent", f.bytes_sent},
                   {"front_to_back", f.front_to_back},
                   {"busy_ms", busy_json(record.busy.data() + i * rank_count * kBusyValues, rank_count)},
                   {"process", process_json(record.process.data() + i * rank_count * kProcessValues, rank_count)}});
  }
  return out;
}

nlohmann::json summary_json(const DistributedRenderer& renderer, const OrbitRecord& record, size_t rank_count) {
  const std::vector<FrameRow>& rows = record.rows;
  const std::vector<int64_t>& process = record.process;
  double frame_ms = 0, shadow_ms = 0, bytes = 0;
  for (const FrameRow& f : rows) frame_ms += f.frame_ms, shadow_ms += f.shadow_ms, bytes += f.bytes_sent;
  const double frames = double(rows.size());
  // Each rank's VmHWM after the last frame: what a cluster job must fit per node (#13).
  nlohmann::json peak = nlohmann::json::array();
  for (size_t r = 0; r < rank_count && !rows.empty(); ++r)
    peak.push_back(process[((rows.size() - 1) * rank_count + r) * kProcessValues + 1]);
  return {{"frames", rows.size()},
          {"ranks", rank_count},
          {"bricks", renderer.bricks().size()},
          {"average_fps", frame_ms > 0 ? 1000.0 * frames / frame_ms : 0.0},
          // One brick has no shadow pass (its light buffer starts at full transmittance).
          {"average_shadow_fps", renderer.bricks().size() > 1 && shadow_ms > 0
                                     ? nlohmann::json(1000.0 * frames / shadow_ms)
                                     : nlohmann::json(nullptr)},
          {"shadow_overhead", frame_ms > 0 ? shadow_ms / frame_ms : 0.0},
          {"bytes_sent_per_rank_per_frame", frames > 0 ? bytes / frames / double(rank_count) : 0.0},
          {"peak_resident_bytes_per_rank", peak},
          {"per_frame", rows_json(record, rank_count)}};
}

}  // namespace

nlohmann::json run_orbit(DistributedRenderer& renderer, Communicator* ranks, const Scene& scene, int frames,
                         const std::function<void(int)>& on_frame) {
  const size_t rank_count = ranks ? size_t(ranks->size()) : 1;
  OrbitRecord record;
  record.rows.reserve(size_t(frames));
  record.process.reserve(size_t(frames) * rank_count * kProcessValues);
  record.busy.reserve(size_t(frames) * rank_count * kBusyValues);
  for (int i = 0; i < frames; ++i) {
    nlohmann::json st;
    renderer.render(orbit_frame(scene, i, frames), &st);
    record.rows.push_back(frame_row(st));
    append_busy(st, record.busy);
    const std::vector<int64_t> p = process_values(ranks, rank_count);
    record.process.insert(record.process.end(), p.begin(), p.end());
    if (on_frame) on_frame(i + 1);
  }
  return summary_json(renderer, record, rank_count);
}

}  // namespace dtvr
