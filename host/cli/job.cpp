#include "host/cli/job.h"

#include <vector>

#include "comm/collectives.h"
#include "host/cl/cl_runtime.h"
#include "host/cli/job_split.h"
#include "host/core/error.h"
#include "host/io/scene_file.h"
#include "host/io/volume_io.h"
#include "host/slicing/distributed_renderer.h"

namespace dtvr {

namespace {

constexpr int kSetupTag = (1 << 30) + 10;
constexpr int kRangeTag = (1 << 30) + 11;
constexpr int kWorkersTag = (1 << 30) + 12;

// The methods that cannot share a frame among ranks refuse several.
void check_method_fits_ranks(const RenderOptions& options) {
  if (!options.ranks || options.ranks->size() <= 1) return;
  if (options.method == Method::Reference) throw Error("--method reference runs on one rank only");
  if (options.method == Method::LightVolume) throw Error("--method lightvolume runs in one process only");
}

// The slicer reads each brick where it renders it, so its ranks leave the voxels in the
// file (issue #13); the other methods read the whole volume. A data range to scan is
// shared out among the ranks by slabs (then reduced: reduce_data_range).
VolumeLoading volume_loading(const RenderOptions& options, Communicator* ranks, bool* range_is_partial) {
  VolumeLoading loading;
  loading.residency = options.method == Method::Slicing ? VoxelResidency::OnDemand : VoxelResidency::Whole;
  loading.part = ranks ? ranks->rank() : 0;
  loading.parts = ranks ? ranks->size() : 1;
  loading.range_is_partial = range_is_partial;
  return loading;
}

// After every rank's setup worked, so that none waits for a rank that failed.
void reduce_data_range(Job& job, Communicator* ranks) {
  std::vector<glm::dvec2> parts;
  for (const std::vector<double>& r : allgather_values<double>(ranks, {job.volume.range_lo, job.volume.range_hi}, kRangeTag))
    parts.emplace_back(r.at(0), r.at(1));
  combine_data_range(job.volume, parts);
}

// Whether the job picks its own split (automatic_bricks): the slicer, and no split named.
bool splits_itself(const Job& job) { return job.options.method == Method::Slicing && !job.scene.distribution.given; }

// A job without a named split takes one for its workers: every rank's devices (rank 0's
// none with --display-rank), counted on every rank alike, after every rank's setup worked.
// Several devices in one process count too: `--device 0,1` asks for both, and a split is
// what puts both to work (one device, the default, keeps one brick).
void pick_bricks(Job& job, Communicator* ranks, int my_devices) {
  if (!splits_itself(job)) return;
  const auto devices = allgather_values<double>(ranks, {double(my_devices)}, kWorkersTag);
  int workers = 0;
  for (size_t r = 0; r < devices.size(); ++r)
    if (!(job.options.distributed.display_rank && r == 0)) workers += int(devices[r].at(0));
  job.scene.distribution.bricks = automatic_bricks(job.scene, job.volume.dims, workers,
                                                   job.options.distributed.local_scattering);
}

}  // namespace

OptionSpec scene_option() {
  return {"--scene", "S.json", read::text(), "", "the scene file (SPEC section 4); default: the embedded one"};
}

void agree_on_setup(Session& session, const std::string& my_error) {
  if (!session.ranks) {
    if (!my_error.empty()) throw Error(my_error);
    return;
  }
  const std::vector<std::string> errors = allgather_strings(session.ranks.get(), my_error, kSetupTag);
  for (size_t r = 0; r < errors.size(); ++r)
    if (!errors[r].empty())
      throw Error(int(r) == session.rank ? errors[r] : "rank " + std::to_string(r) + ": " + errors[r]);
}

Job load_job(const OptionValues& o, Session& session) {
  Job job;
  std::string error;
  bool range_is_partial = false;
  int my_devices = 0;
  try {
    job.scene = o.has("--scene") ? load_scene_file(o.get<std::string>("--scene", "")) : default_scene();
    o.override_scene(job.scene);
    o.set_render_options(job.options);
    job.options.ranks = session.ranks.get();
    check_method_fits_ranks(job.options);
    job.volume = load_volume(job.scene.volume, volume_loading(job.options, session.ranks.get(), &range_is_partial));
    if (job.options.method == Method::Slicing) DistributedRenderer::check_volume(job.volume, job.options.distributed);
    if (splits_itself(job)) my_devices = int(select_devices(job.options.distributed.devices).size());
  } catch (const Error& e) {
    error = e.what();
  }
  agree_on_setup(session, error);
  if (range_is_partial) reduce_data_range(job, session.ranks.get());
  pick_bricks(job, session.ranks.get(), my_devices);
  resolve_scene(job.scene, job.volume);
  return job;
}

}  // namespace dtvr
