#include "bench/sim/sim_job.h"

#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>

#include "host/cli/job_split.h"
#include "host/core/error.h"
#include "host/io/scene_file.h"
#include "host/io/volume_io.h"
#include "host/slicing/assignment.h"

namespace dtvr {

namespace {

glm::ivec3 parse_triple(const std::string& text, const char* what) {
  glm::ivec3 v;
  char a = 0, b = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> v.x >> a >> v.y >> b >> v.z) || a != ',' || b != ',' || (in >> extra) || v.x < 1 || v.y < 1 ||
      v.z < 1)
    throw Error(std::string(what) + ": expected three positive integers X,Y,Z, got \"" + text + "\"");
  return v;
}

int parse_positive(const std::string& text, const char* what) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 1 || v > (1 << 20))
    throw Error(std::string(what) + ": expected a positive integer, got \"" + text + "\"");
  return int(v);
}

std::vector<CompositeStrategy> parse_strategies(const std::string& text) {
  if (text == "all") return all_composite_strategies();
  return {parse_composite_strategy(text)};
}

void parse_size(const std::string& text, SimOptions& o) {
  const size_t x = text.find('x');
  if (x == std::string::npos) throw Error("--size: expected WxH, got \"" + text + "\"");
  o.width = parse_positive(text.substr(0, x), "--size");
  o.height = parse_positive(text.substr(x + 1), "--size");
}

// One option and its value.
void apply_option(SimOptions& o, const std::string& name, const std::string& value) {
  if (name == "--scene") o.scene_path = value;
  else if (name == "--json") o.json_path = value;
  else if (name == "--frames") o.frames = parse_positive(value, "--frames");
  else if (name == "--bricks") o.bricks = parse_triple(value, "--bricks");
  else if (name == "--volume-dims") o.volume_dims = parse_triple(value, "--volume-dims");
  else if (name == "--size") parse_size(value, o);
  else if (name == "--light-resolution") o.light_resolution = parse_positive(value, "--light-resolution");
  else if (name == "--compositing") o.strategies = parse_strategies(value);
  else if (name == "--wire") o.wire = parse_wire_format(value);
  else if (name == "--maps-per-sweep") o.maps_per_sweep = parse_positive(value, "--maps-per-sweep");
  else throw Error("unknown option " + name + " (see bench/README.md#dtvr-sim)");
}

// A volume of `dims` with the extent of `like` and no voxels: the geometry of a larger
// scan of the same object. Without voxels its bricks' value ranges stay open, so every
// brick counts as visible.
Volume stand_in_volume(const Volume& like, const glm::ivec3& dims) {
  Volume v;
  v.dims = dims;
  v.spacing = like.extent() / glm::dvec3(dims);
  v.type = like.type;
  v.range_lo = like.range_lo;
  v.range_hi = like.range_hi;
  return v;
}

void apply_scene_overrides(const SimOptions& o, Scene& s) {
  if (o.width > 0) s.image.width = o.width, s.image.height = o.height;
  if (o.light_resolution > 0) s.quality.light_resolution = o.light_resolution;
}

// Bricks to workers as DistributedRenderer does: equal speeds (one device per rank).
BrickPlacement place_bricks(const std::vector<Brick>& bricks, int ranks) {
  BrickPlacement p;
  for (int r = 0; r < ranks; ++r) p.rank_of_worker.push_back(r);
  p.worker_of_brick = assign_by_speed(brick_costs(bricks), std::vector<double>(size_t(ranks), 1.0));
  std::vector<int> held(size_t(ranks), 0);
  for (int w : p.worker_of_brick)
    if (++held[size_t(w)] > 1)
      throw Error(std::to_string(bricks.size()) + " bricks on " + std::to_string(ranks) +
                  " ranks puts several on one rank; give at most one brick per rank (--bricks)");
  return p;
}

}  // namespace

SimOptions parse_sim_options(int argc, char** argv) {
  SimOptions o;
  for (int i = 0; i < argc; ++i) {
    const std::string name = argv[i];
    if (i + 1 >= argc) throw Error("option " + name + " needs a value");
    apply_option(o, name, argv[++i]);
  }
  return o;
}

SimJob make_sim_job(const SimOptions& options, int ranks) {
  SimJob job;
  job.options = options;
  job.scene = options.scene_path.empty() ? default_scene() : load_scene_file(options.scene_path);
  apply_scene_overrides(options, job.scene);
  job.volume = load_volume(job.scene.volume);
  if (options.volume_dims.x > 0) job.volume = stand_in_volume(job.volume, options.volume_dims);
  resolve_scene(job.scene, job.volume);
  const glm::ivec3 counts = options.bricks.x > 0 ? options.bricks : suggest_bricks(job.volume.dims, ranks);
  job.bricks = make_bricks(job.volume, counts);
  job.visible = job.volume.resident()
                    ? visible_bricks(job.bricks, job.volume, job.scene.transfer_function, job.scene.quality.tf_table_size)
                    : std::vector<char>(job.bricks.size(), 1);
  job.placement = place_bricks(job.bricks, ranks);
  return job;
}

const SimJob& shared_sim_job(const SimOptions& options, int ranks) {
  static std::unique_ptr<const SimJob> job;  // all ranks of a run pass the same arguments
  if (!job) job = std::make_unique<const SimJob>(make_sim_job(options, ranks));
  return *job;
}

}  // namespace dtvr
