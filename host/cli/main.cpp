// dtvr — the command-line tool (SPEC §5).
//   dtvr render [--scene S.json] [--out I.exr|I.png] [options]   render a scene
//   dtvr orbit --scene S.json --frames N --json OUT.json         the paper's benchmark
//   dtvr view [--scene S.json] [--port P] [options]              the viewer (SPEC §7,
//                                                               host/cli/view_command.h)
//   dtvr info FILE|SCENE [--np N] [--bricks X,Y,Z]              plan a job (host/cli/info_command.h)
//   dtvr devices                                                list OpenCL devices
// Every option is declared once, with its range and help (file_options and
// orbit_options here, the render options in host/cli/render_options.h); parsing, the
// checks of the values and --help all come from those tables (host/cli/options.h).
// Under mpirun every rank runs the same command; rank 0 writes the outputs. Every
// failure ends with one line "dtvr: error: ..." on stderr and a non-zero exit: input
// errors are agreed on by all ranks and printed by rank 0 alone; a failure while
// rendering is printed by the rank that saw it, which then ends the job.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "host/io/atomic_file.h"
#include "host/cl/cl_runtime.h"
#include "comm/collectives.h"
#include "comm/mpi_communicator.h"
#include "host/cli/job.h"
#include "host/cli/options.h"
#include "host/cli/info_command.h"
#include "host/cli/view_command.h"
#include "host/cli/orbit.h"
#include "host/cli/progress.h"
#include "host/cli/render_options.h"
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
using dtvr::Job;
using dtvr::Session;
using dtvr::OptionSpec;
using dtvr::OptionValues;

// dtvr's own options: the files render reads and writes (orbit takes them too), then
// the orbit's. The options of how to render (host/cli/render_options.h) are shared with
// the benchmarks.
const std::vector<OptionSpec>& file_options() {
  static const std::vector<OptionSpec> specs = {
      dtvr::scene_option(),
      {"--out", "IMAGE.exr|IMAGE.png", dtvr::read::text(), "",
       ".exr: float RGBA, premultiplied, linear; .png: 8-bit\n"
       "sRGB over image.background (default dtvr.png)"},
      // Counting samples adds atomics to the kernels, so only --stats asks for it.
      {"--stats", "FILE.json", dtvr::read::text(), "", "device time per pass, slices, samples, wall time", nullptr,
       [](const dtvr::OptionValue&, dtvr::RenderOptions& o) { o.distributed.brick.count_samples = true; }},
  };
  return specs;
}

const std::vector<OptionSpec>& orbit_options() {
  static const std::vector<OptionSpec> specs = {
      {"--frames", "N", dtvr::read::integer(1, 100000), "", "frames of the orbit (default 36)"},
      {"--json", "OUT.json", dtvr::read::text(), "", "the orbit's summary and per-frame rows"},
  };
  return specs;
}

// render and orbit take every option (as they always have); --help lists each where it acts.
OptionValues parse_dtvr_options(int argc, char** argv) {
  static const std::vector<OptionSpec> all =
      dtvr::concat(dtvr::concat(file_options(), dtvr::render_options()), orbit_options());
  return dtvr::parse_options(all, dtvr::arguments(argc, argv, 2), "dtvr");
}

std::string usage() {
  return "usage:\n"
         "  dtvr render [--scene S.json] [--out IMAGE.exr|IMAGE.png] [options]\n"
         "      (no --scene: the embedded default scene; no --out: dtvr.png)\n"
         "  dtvr orbit [--scene S.json] [--frames N] [--json OUT.json] [render options]\n"
         "      renders N frames (default 36) while the volume turns about two axes and reports\n"
         "      average fps, shadow-pass fps, shadow overhead and bytes sent per rank per frame\n"
         "  dtvr view [--scene S.json] [--port P] [--bind ADDR] [--token T] [--fps F] [render options]\n"
         "      serves the scene to a browser (SPEC section 7): prints the URL to open; drag to orbit,\n"
         "      edit light and transfer function; under mpirun rank 0 serves and every rank renders\n"
         "  dtvr info FILE|SCENE [--np N] [--bricks X,Y,Z]\n"
         "      a volume (any format) or a scene's: dims, spacing, type, value and TF ranges, a histogram,\n"
         "      memory; with --np the brick split and each rank's share, to plan a cluster job\n"
         "  dtvr devices                   list OpenCL platforms and devices\n"
         "options of render (orbit takes them too):\n" +
         dtvr::format_options(dtvr::concat(file_options(), dtvr::render_options())) +
         "options of orbit:\n" + dtvr::format_options(orbit_options()) +
         "options of view:\n" + dtvr::format_options(dtvr::view_options()) +
         "options of info:\n" + dtvr::format_options(dtvr::info_options()) +
         "Under mpirun -np N every rank takes a share of the bricks; rank 0 writes the files.\n"
         "On a terminal, long runs (--method reference, orbit) show their progress on stderr.\n";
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

// The reference's rows as they are done, on rank 0's terminal.
void show_reference_rows(Job& job, const Session& session, dtvr::Progress& progress) {
  if (job.options.method == dtvr::Method::Reference && session.rank == 0)
    job.options.progress = [&progress](int done, int) { progress.update(done); };
}

// --stats: the render's numbers beside the image; without them the image goes too.
void write_stats(dtvr::RenderResult& result, const Job& job, const std::string& out, const std::string& path) {
  result.stats["image"] = out;
  result.stats["width"] = job.scene.image.width;
  result.stats["height"] = job.scene.image.height;
  try {
    dtvr::write_text_atomically(path, result.stats.dump(2) + "\n");
  } catch (const Error&) {
    std::error_code ignored;  // all outputs or none (SPEC §5)
    std::filesystem::remove(out, ignored);
    throw;
  }
}

int run_render(int argc, char** argv, Session& session) {
  const OptionValues o = parse_dtvr_options(argc, argv);
  const std::string out = o.get<std::string>("--out", "dtvr.png");
  // Check what can be checked before spending time on the render.
  check_image_path(out);
  if (o.has("--stats")) check_output_folder(o.get<std::string>("--stats", ""));
  Job job = load_job(o, session);
  session.rendering = true;
  nlohmann::json plan;
  plan_quality(job, session, plan);
  dtvr::Progress progress("dtvr: reference", "rows", job.scene.image.height);
  show_reference_rows(job, session, progress);
  dtvr::RenderResult result = dtvr::render(job.scene, job.volume, job.options);
  progress.clear();
  if (!plan.is_null()) result.stats["quality_plan"] = plan;
  if (session.rank != 0) return 0;
  dtvr::write_image(result.image, job.scene.image.background, out);
  if (o.has("--stats")) write_stats(result, job, out, o.get<std::string>("--stats", ""));
  return 0;
}

void print_orbit_summary(const nlohmann::json& summary, int frames) {
  const nlohmann::json& shadow_fps = summary["average_shadow_fps"];
  std::printf("%d frames, %zu ranks, %zu bricks: %.2f fps, shadow pass %s fps, shadow overhead %.1f%%, "
              "%.0f bytes sent per rank per frame\n",
              frames, summary["ranks"].get<size_t>(), summary["bricks"].get<size_t>(),
              summary["average_fps"].get<double>(),
              shadow_fps.is_null() ? "-" : std::to_string(shadow_fps.get<double>()).c_str(),
              100 * summary["shadow_overhead"].get<double>(),
              summary["bytes_sent_per_rank_per_frame"].get<double>());
}

int run_orbit(int argc, char** argv, Session& session) {
  const OptionValues o = parse_dtvr_options(argc, argv);
  const int frames = o.get<int>("--frames", 36);
  if (o.has("--json")) check_output_folder(o.get<std::string>("--json", ""));
  if (o.has("--out")) check_image_path(o.get<std::string>("--out", ""));
  const auto t0 = std::chrono::steady_clock::now();
  Job job = load_job(o, session);
  if (job.options.method != dtvr::Method::Slicing) throw Error("orbit: only --method slicing");
  session.rendering = true;
  nlohmann::json plan;
  plan_quality(job, session, plan);
  const auto t1 = std::chrono::steady_clock::now();
  dtvr::DistributedRenderer renderer(job.options.ranks, job.volume, job.scene.distribution.bricks,
                                     job.options.distributed);
  const auto t2 = std::chrono::steady_clock::now();
  renderer.render(job.scene, nullptr);  // warm-up: kernel builds, first uploads
  const auto t3 = std::chrono::steady_clock::now();
  dtvr::Progress progress("dtvr orbit", "frames", frames, session.rank == 0 ? dtvr::terminal_stderr() : nullptr);
  nlohmann::json summary =
      dtvr::run_orbit(renderer, job.options.ranks, job.scene, frames, [&progress](int done) { progress.update(done); });
  progress.clear();
  if (session.rank != 0) return 0;
  summary["scene"] = o.get<std::string>("--scene", "(default scene)");
  summary["compositing"] = dtvr::composite_strategy_name(job.options.distributed.strategy);
  summary["width"] = job.scene.image.width;
  summary["height"] = job.scene.image.height;
  // Rank 0's clock: loading the scene and the volume's header (and scanning a range),
  // the renderer's set-up (devices, calibration, reading each brick's value range), and
  // the warm-up frame (kernel builds, every brick read from its file and uploaded).
  const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  summary["load_ms"] = ms(t0, t1);
  summary["setup_ms"] = ms(t1, t2);
  summary["first_frame_ms"] = ms(t2, t3);
  // The file first: a run whose --json cannot be written reports only the error.
  if (o.has("--json")) dtvr::write_text_atomically(o.get<std::string>("--json", ""), summary.dump(2) + "\n");
  print_orbit_summary(summary, frames);
  return 0;
}

// The command of argv[1]; an unknown one sets `failure` and returns 2.
int run_command(int argc, char** argv, Session& session, std::string& failure) {
  const std::string command = argc > 1 ? argv[1] : "";
  if (command == "render") return run_render(argc, argv, session);
  if (command == "orbit") return run_orbit(argc, argv, session);
  if (command == "view") return dtvr::run_view(argc, argv, session);
  if (command == "info") return dtvr::run_info(argc, argv, session);
  if (command == "devices") return session.rank == 0 ? run_devices() : 0;
  if (command == "--help" || command == "-h" || command == "help") {
    if (session.rank == 0) std::fputs(usage().c_str(), stdout);
    return 0;
  }
  if (session.rank == 0) std::fputs(usage().c_str(), stderr);
  failure = command.empty() ? "no command given" : "unknown command " + command;
  return 2;
}

// The one-line text of the exception being handled.
std::string current_failure() {
  try {
    throw;
  } catch (const dtvr::Error& e) {
    return e.what();
  } catch (const cl::Error& e) {
    return dtvr::cl_error_text(e);
  } catch (const std::bad_alloc&) {
    return "out of host memory";
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "unknown failure";
  }
}

// The one error line (SPEC §5); a rank that fails mid-frame ends the whole job.
void report_failure(const Session& session, const std::string& failure) {
  // Peers may be waiting on this rank mid-frame: end the whole job rather than hang it.
  // The abort prints the line itself ("dtvr: error: rank R: ..."), once.
  if (session.ranks && session.rendering) session.ranks->abort(failure);
  if (session.rank == 0 || session.rendering)
    std::fprintf(stderr, "dtvr: error: %s%s\n",
                 session.rank == 0 ? "" : ("rank " + std::to_string(session.rank) + ": ").c_str(),
                 failure.c_str());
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
    status = run_command(argc, argv, session, failure);
  } catch (...) {
    failure = current_failure();
  }
  if (!failure.empty()) {
    report_failure(session, failure);
    if (status == 0) status = 1;
  }
  session.ranks.reset();
  dtvr::mpi_finalize();
  return status;
}
