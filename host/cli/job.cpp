#include "host/cli/job.h"

#include <vector>

#include "comm/collectives.h"
#include "host/core/error.h"
#include "host/io/scene_file.h"
#include "host/io/volume_io.h"

namespace dtvr {

namespace {

constexpr int kSetupTag = (1 << 30) + 10;

// The methods that cannot share a frame among ranks refuse several.
void check_method_fits_ranks(const RenderOptions& options) {
  if (!options.ranks || options.ranks->size() <= 1) return;
  if (options.method == Method::Reference) throw Error("--method reference runs on one rank only");
  if (options.method == Method::LightVolume) throw Error("--method lightvolume runs in one process only");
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
  try {
    job.scene = o.has("--scene") ? load_scene_file(o.get<std::string>("--scene", "")) : default_scene();
    o.override_scene(job.scene);
    o.set_render_options(job.options);
    job.options.ranks = session.ranks.get();
    check_method_fits_ranks(job.options);
    job.volume = load_volume(job.scene.volume);
    resolve_scene(job.scene, job.volume);
  } catch (const Error& e) {
    error = e.what();
  }
  agree_on_setup(session, error);
  return job;
}

}  // namespace dtvr
