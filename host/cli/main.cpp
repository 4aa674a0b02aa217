// dtvr — the command-line tool (SPEC §5).
//   dtvr render [--scene S.json] [--out I.exr|I.png] [options]   render a scene
//   dtvr orbit --scene S.json --frames N --json OUT.json         the paper's benchmark
//   dtvr devices                                                list OpenCL devices
// Under mpirun every rank runs the same command; rank 0 writes the outputs. Every
// failure ends with one line "dtvr: error: ..." on stderr and a non-zero exit: input
// errors are agreed on by all ranks and printed by rank 0 alone; a failure while
// rendering is printed by the rank that saw it, which then ends the job.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "host/io/atomic_file.h"
#include "host/cl/cl_runtime.h"
#include "comm/collectives.h"
#include "comm/mpi_communicator.h"
#include "host/cli/option_values.h"
#include "host/cli/orbit.h"
#include "host/core/error.h"
#include "host/core/image.h"
#include "host/io/image_io.h"
#include "host/io/scene_file.h"
#include "host/methods/render.h"
#include "host/methods/quality_planner.h"
#include "host/core/scene.h"
#include "host/io/volume_io.h"

namespace {

using dtvr::Communicator;
using dtvr::Error;
using dtvr::parse_double;
using dtvr::parse_int;
using dtvr::parse_int_list;

const char* const kUsage =
    "usage:\n"
    "  dtvr render [--scene S.json] [--out IMAGE.exr|IMAGE.png] [options]\n"
    "      (no --scene: the embedded default scene; no --out: dtvr.png)\n"
    "    --method slicing|lightvolume|reference\n"
    "                                 half-angle slicing on OpenCL (default), ray casting\n"
    "                                 with a 3D light volume on one OpenCL device (one\n"
    "                                 process; step = slice spacing), or the CPU reference\n"
    "                                 integrator of SPEC section 2\n"
    "    --light-volume-resolution N  lightvolume: texels per side of the light volume\n"
    "                                 (default: one per voxel, at most the light resolution)\n"
    "    --device D                   device index or name substring (see `dtvr devices`);\n"
    "                                 a comma-separated list uses several devices\n"
    "    --bricks X,Y,Z               overrides distribution.bricks\n"
    "    --slice-spacing S|auto       overrides quality.slice_spacing\n"
    "    --light-resolution N         overrides quality.light_resolution\n"
    "    --error-target E             overrides quality.error_target: RMS error to aim for;\n"
    "                                 picks auto spacing and light resolution from a pilot\n"
    "    --early-termination on|off   overrides quality.early_termination\n"
    "    --tf-table-size N            overrides quality.tf_table_size\n"
    "    --preintegrated on|off       overrides quality.preintegrated\n"
    "    --size WxH                   overrides image.width and image.height\n"
    "    --reference-step H           reference integrator step along eye and light rays\n"
    "    --local-size X,Y             work-group size of the slice kernels, in pixels (default:\n"
    "                                 the device's tuning file, else 16,8; see dtvr-micro tune)\n"
    "    --vector-width N             pixels per work-item: 4, 8, 16 (explicit vectors) or 1\n"
    "                                 (scalar); default 16 on CPU devices, 1 elsewhere\n"
    "    --skip-empty on|off          empty-space skipping by 8^3 cells (default on; exact)\n"
    "    --buffer-precision P         eye and light buffers as float32 (default) or float16\n"
    "    --compositing S              pipeline (the paper's, default), direct or binary-swap\n"
    "    --wire F                     shadow maps and framelets on the wire: sparse (default;\n"
    "                                 lossless, only non-empty pixels), dense or sparse16 (half)\n"
    "    --display-rank on|off        rank 0 renders no brick, only shows (needs >= 2 ranks)\n"
    "    --device-memory-mb M         cap on brick voxels resident per device (streams bricks)\n"
    "    --calibrate on|off           map bricks by measured device speed (default on)\n"
    "    --stats FILE.json            device time per pass, slices, samples, wall time\n"
    "  dtvr orbit [--scene S.json] [--frames N] [--json OUT.json] [render options]\n"
    "      renders N frames (default 36) while the volume turns about two axes and reports\n"
    "      average fps, shadow-pass fps, shadow overhead and bytes sent per rank per frame\n"
    "  dtvr devices                   list OpenCL platforms and devices\n"
    "Under mpirun -np N every rank takes a share of the bricks; rank 0 writes the files.\n";

// --name value pairs; every option takes exactly one value.
std::map<std::string, std::string> parse_options(int argc, char** argv, int first) {
  static const std::vector<std::string> known = {
      "--scene", "--out", "--method", "--device", "--bricks", "--slice-spacing",
      "--light-resolution", "--error-target", "--early-termination", "--tf-table-size", "--preintegrated", "--size",
      "--reference-step", "--light-volume-resolution", "--local-size", "--vector-width", "--skip-empty", "--buffer-precision", "--stats", "--compositing", "--wire", "--display-rank",
      "--device-memory-mb", "--calibrate", "--frames", "--json"};
  std::map<std::string, std::string> out;
  for (int i = first; i < argc; ++i) {
    std::string name = argv[i], value;
    const size_t eq = name.find('=');
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      throw Error(name + ": missing value");
    }
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw Error(name + ": unknown option (see `dtvr --help`)");
    out[name] = value;
  }
  return out;
}

void apply_overrides(dtvr::Scene& scene, std::map<std::string, std::string>& o) {
  if (o.count("--bricks")) {
    auto b = parse_int_list("--bricks", o["--bricks"], 3, ',', 1, 1 << 16);
    scene.distribution.bricks = {b[0], b[1], b[2]};
  }
  if (o.count("--slice-spacing")) {
    const std::string& v = o["--slice-spacing"];
    scene.quality.slice_spacing = v == "auto" ? 0.0 : parse_double("--slice-spacing", v);
    if (v != "auto" && scene.quality.slice_spacing <= 0)
      throw Error("--slice-spacing: expected a positive number or auto");
  }
  if (o.count("--light-resolution")) {
    scene.quality.light_resolution = parse_int("--light-resolution", o["--light-resolution"], 2, 8192);
    scene.quality.light_resolution_given = true;
  }
  if (o.count("--error-target")) {
    scene.quality.error_target = parse_double("--error-target", o["--error-target"]);
    if (!(scene.quality.error_target > 0 && scene.quality.error_target < 1))
      throw Error("--error-target: expected a number in (0, 1)");
  }
  if (o.count("--early-termination")) {
    const std::string& v = o["--early-termination"];
    if (v != "on" && v != "off") throw Error("--early-termination: expected on or off");
    scene.quality.early_termination = v == "on";
  }
  if (o.count("--tf-table-size"))
    scene.quality.tf_table_size = parse_int("--tf-table-size", o["--tf-table-size"], 2, 65536);
  if (o.count("--preintegrated")) {
    const std::string& v = o["--preintegrated"];
    if (v != "on" && v != "off") throw Error("--preintegrated: expected on or off");
    scene.quality.preintegrated = v == "on";
  }
  if (o.count("--size")) {
    auto wh = parse_int_list("--size", o["--size"], 2, 'x', 1, 16384);
    scene.image.width = wh[0];
    scene.image.height = wh[1];
  }
}

// An output path must be in an existing folder (else the render would be wasted).
void check_output_folder(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw Error(path + ": cannot write: folder " + parent.string() + " does not exist");
}

int run_devices() {
  const std::vector<dtvr::DeviceInfo> devices = dtvr::list_devices();
  if (devices.empty()) throw Error(dtvr::kNoDeviceMessage);
  for (const dtvr::DeviceInfo& d : devices)
    std::printf("%d: %s | %s | %s | %u compute units | %.0f MiB | %s | driver %s\n", d.index,
                d.name.c_str(), d.platform_name.c_str(), d.type.c_str(), d.compute_units,
                d.global_mem / 1048576.0, d.version.c_str(), d.driver.c_str());
  return 0;
}

bool parse_switch(const std::string& option, const std::string& v) {
  if (v != "on" && v != "off") throw Error(option + ": expected on or off, got \"" + v + "\"");
  return v == "on";
}

// The process's place among MPI ranks (none when not launched by mpirun).
struct Session {
  std::unique_ptr<Communicator> ranks;
  int rank = 0;
  bool rendering = false;  // past the setup every rank agreed on
};


constexpr int kSetupTag = (1 << 30) + 10;

// Every rank reports whether its setup worked; if any failed, every rank throws the
// first failure's message (so rank 0 can print it once and all exit alike).
void agree_on_setup(Session& session, const std::string& my_error) {
  if (!session.ranks) {
    if (!my_error.empty()) throw Error(my_error);
    return;
  }
  const std::vector<std::string> errors = dtvr::allgather_strings(session.ranks.get(), my_error, kSetupTag);
  for (size_t r = 0; r < errors.size(); ++r)
    if (!errors[r].empty())
      throw Error(int(r) == session.rank ? errors[r] : "rank " + std::to_string(r) + ": " + errors[r]);
}

struct Job {
  dtvr::Scene scene;
  dtvr::Volume volume;
  dtvr::RenderOptions options;
};

// Scene, overrides, volume and options, shared by render and orbit.
Job load_job(std::map<std::string, std::string>& o, Session& session) {
  Job job;
  std::string error;
  try {
    job.scene = o.count("--scene") ? dtvr::load_scene_file(o["--scene"]) : dtvr::default_scene();
    apply_overrides(job.scene, o);
    dtvr::RenderOptions& options = job.options;
    if (o.count("--method")) options.method = dtvr::parse_method(o["--method"]);
    if (o.count("--device")) options.distributed.devices = o["--device"];
    if (o.count("--reference-step"))
      options.reference_eye_step = options.reference_light_step =
          parse_double("--reference-step", o["--reference-step"]);
    if (o.count("--light-volume-resolution"))
      options.light_volume_resolution =
          parse_int("--light-volume-resolution", o["--light-volume-resolution"], 2, 16384);
    if (o.count("--local-size")) {
      auto l = parse_int_list("--local-size", o["--local-size"], 2, ',', 1, 1024);
      options.distributed.brick.local_x = l[0];
      options.distributed.brick.local_y = l[1];
    }
    if (o.count("--vector-width"))
      options.distributed.brick.vector_width = parse_int("--vector-width", o["--vector-width"], 1, 16);
    if (o.count("--skip-empty"))
      options.distributed.brick.skip_empty = parse_switch("--skip-empty", o["--skip-empty"]);
    if (o.count("--compositing"))
      options.distributed.strategy = dtvr::parse_composite_strategy(o["--compositing"]);
    if (o.count("--buffer-precision")) {
      const std::string& p = o["--buffer-precision"];
      if (p != "float32" && p != "float16") throw Error("--buffer-precision: expected float32 or float16");
      options.distributed.brick.half_buffers = p == "float16";
    }
    if (o.count("--wire")) options.distributed.wire = dtvr::parse_wire_format(o["--wire"]);
    if (o.count("--display-rank"))
      options.distributed.display_rank = parse_switch("--display-rank", o["--display-rank"]);
    if (o.count("--device-memory-mb"))
      options.distributed.device_memory_cap =
          size_t(parse_int("--device-memory-mb", o["--device-memory-mb"], 1, 1 << 20)) << 20;
    if (o.count("--calibrate")) options.distributed.calibrate = parse_switch("--calibrate", o["--calibrate"]);
    options.distributed.brick.count_samples = o.count("--stats") > 0;
    options.ranks = session.ranks.get();
    if (options.method == dtvr::Method::Reference && session.ranks && session.ranks->size() > 1)
      throw Error("--method reference runs on one rank only");
    if (options.method == dtvr::Method::LightVolume && session.ranks && session.ranks->size() > 1)
      throw Error("--method lightvolume runs in one process only");
    job.volume = dtvr::load_volume(job.scene.volume);
    dtvr::resolve_scene(job.scene, job.volume);
  } catch (const Error& e) {
    error = e.what();
  }
  agree_on_setup(session, error);
  return job;
}

// quality.error_target: settings from a pilot render (host/quality_planner.h).
void plan_quality(Job& job, const Session& session, nlohmann::json& plan) {
  if (!(job.scene.quality.error_target > 0)) return;
  dtvr::apply_error_target(job.scene, job.volume, job.options, &plan);
  if (session.rank == 0 && plan.contains("target_met") && !plan["target_met"].get<bool>())
    std::fprintf(stderr, "dtvr: warning: quality.error_target %g is out of reach; rendering at the most "
                 "accurate settings tried (predicted RMS %.3g)\n", job.scene.quality.error_target,
                 plan["predicted_rms"].get<double>());
}

void check_image_path(const std::string& out) {
  std::string ext = std::filesystem::path(out).extension().string();
  for (char& c : ext) c = char(std::tolower(c));
  if (ext != ".exr" && ext != ".png") throw Error(out + ": unsupported image extension (use .exr or .png)");
  check_output_folder(out);
}

int run_render(int argc, char** argv, Session& session) {
  auto o = parse_options(argc, argv, 2);
  const std::string out = o.count("--out") ? o["--out"] : "dtvr.png";
  // Check what can be checked before spending time on the render.
  check_image_path(out);
  if (o.count("--stats")) check_output_folder(o["--stats"]);
  Job job = load_job(o, session);
  session.rendering = true;
  nlohmann::json plan;
  plan_quality(job, session, plan);
  dtvr::RenderResult result = dtvr::render(job.scene, job.volume, job.options);
  if (!plan.is_null()) result.stats["quality_plan"] = plan;
  if (session.rank != 0) return 0;
  dtvr::write_image(result.image, job.scene.image.background, out);
  if (o.count("--stats")) {
    result.stats["image"] = out;
    result.stats["width"] = job.scene.image.width;
    result.stats["height"] = job.scene.image.height;
    try {
      dtvr::write_text_atomically(o["--stats"], result.stats.dump(2) + "\n");
    } catch (const Error&) {
      std::error_code ignored;  // all outputs or none (SPEC §5)
      std::filesystem::remove(out, ignored);
      throw;
    }
  }
  return 0;
}

int run_orbit(int argc, char** argv, Session& session) {
  auto o = parse_options(argc, argv, 2);
  const int frames = o.count("--frames") ? parse_int("--frames", o["--frames"], 1, 100000) : 36;
  if (o.count("--json")) check_output_folder(o["--json"]);
  if (o.count("--out")) check_image_path(o["--out"]);
  Job job = load_job(o, session);
  if (job.options.method != dtvr::Method::Slicing) throw Error("orbit: only --method slicing");
  session.rendering = true;
  nlohmann::json plan;
  plan_quality(job, session, plan);
  dtvr::DistributedRenderer renderer(job.options.ranks, job.volume, job.scene.distribution.bricks,
                                     job.options.distributed);
  renderer.render(job.scene, nullptr);  // warm-up: kernel builds, first uploads
  nlohmann::json summary = dtvr::run_orbit(renderer, job.scene, frames);
  if (session.rank != 0) return 0;
  summary["scene"] = o.count("--scene") ? o["--scene"] : "(default scene)";
  summary["compositing"] = dtvr::composite_strategy_name(job.options.distributed.strategy);
  summary["width"] = job.scene.image.width;
  summary["height"] = job.scene.image.height;
  const nlohmann::json& shadow_fps = summary["average_shadow_fps"];
  std::printf("%d frames, %zu ranks, %zu bricks: %.2f fps, shadow pass %s fps, shadow overhead %.1f%%, "
              "%.0f bytes sent per rank per frame\n",
              frames, summary["ranks"].get<size_t>(), summary["bricks"].get<size_t>(),
              summary["average_fps"].get<double>(),
              shadow_fps.is_null() ? "-" : std::to_string(shadow_fps.get<double>()).c_str(),
              100 * summary["shadow_overhead"].get<double>(),
              summary["bytes_sent_per_rank_per_frame"].get<double>());
  if (o.count("--json")) dtvr::write_text_atomically(o["--json"], summary.dump(2) + "\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Session session;
  int status = 1;
  std::string failure;
  try {
    if (dtvr::mpi_launched()) {
      dtvr::mpi_init(&argc, &argv);
      session.ranks = dtvr::make_mpi_communicator();
      session.rank = session.ranks->rank();
    }
    const std::string command = argc > 1 ? argv[1] : "";
    if (command == "render") {
      status = run_render(argc, argv, session);
    } else if (command == "orbit") {
      status = run_orbit(argc, argv, session);
    } else if (command == "devices") {
      status = session.rank == 0 ? run_devices() : 0;
    } else if (command == "--help" || command == "-h" || command == "help") {
      if (session.rank == 0) std::fputs(kUsage, stdout);
      status = 0;
    } else {
      if (session.rank == 0) std::fputs(kUsage, stderr);
      failure = command.empty() ? "no command given" : "unknown command " + command;
      status = 2;
    }
  } catch (const dtvr::Error& e) {
    failure = e.what();
  } catch (const cl::Error& e) {
    failure = dtvr::cl_error_text(e);
  } catch (const std::bad_alloc&) {
    failure = "out of host memory";
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (!failure.empty()) {
    if (session.rank == 0 || session.rendering)
      std::fprintf(stderr, "dtvr: error: %s%s\n",
                   session.rank == 0 ? "" : ("rank " + std::to_string(session.rank) + ": ").c_str(),
                   failure.c_str());
    if (status == 0) status = 1;
    // Peers may be waiting on this rank mid-frame: end the whole job rather than hang it.
    if (session.ranks && session.rendering) session.ranks->abort(failure);
  }
  session.ranks.reset();
  dtvr::mpi_finalize();
  return status;
}
