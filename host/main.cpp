// dtvr — the command-line tool (SPEC §5).
//   dtvr render [--scene S.json] [--out I.exr|I.png] [options]   render a scene
//   dtvr devices                                                list OpenCL devices
// Every failure ends with one line "dtvr: error: ..." on stderr and a non-zero exit.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "atomic_file.h"
#include "cl_runtime.h"
#include "error.h"
#include "image.h"
#include "renderer.h"
#include "scene.h"
#include "volume_io.h"

namespace {

using dtvr::Error;

const char* const kUsage =
    "usage:\n"
    "  dtvr render [--scene S.json] [--out IMAGE.exr|IMAGE.png] [options]\n"
    "      (no --scene: the embedded default scene; no --out: dtvr.png)\n"
    "    --method slicing|reference   half-angle slicing on OpenCL (default) or the CPU\n"
    "                                 reference integrator of SPEC section 2\n"
    "    --device D                   device index or name substring (see `dtvr devices`);\n"
    "                                 a comma-separated list uses several devices\n"
    "    --bricks X,Y,Z               overrides distribution.bricks\n"
    "    --slice-spacing S|auto       overrides quality.slice_spacing\n"
    "    --light-resolution N         overrides quality.light_resolution\n"
    "    --early-termination on|off   overrides quality.early_termination\n"
    "    --tf-table-size N            overrides quality.tf_table_size\n"
    "    --size WxH                   overrides image.width and image.height\n"
    "    --reference-step H           reference integrator step along eye and light rays\n"
    "    --local-size X,Y             work-group size of the slice kernels\n"
    "    --stats FILE.json            device time per pass, slices, samples, wall time\n"
    "  dtvr devices                   list OpenCL platforms and devices\n";

// --name value pairs; every option takes exactly one value.
std::map<std::string, std::string> parse_options(int argc, char** argv, int first) {
  static const std::vector<std::string> known = {
      "--scene", "--out", "--method", "--device", "--bricks", "--slice-spacing",
      "--light-resolution", "--early-termination", "--tf-table-size", "--size",
      "--reference-step", "--local-size", "--stats"};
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

double parse_double(const std::string& option, const std::string& s) {
  try {
    size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw Error(option + ": expected a number, got \"" + s + "\"");
}

int parse_int(const std::string& option, const std::string& s, int lo, int hi) {
  try {
    size_t used = 0;
    const long v = std::stol(s, &used);
    if (used == s.size() && v >= lo && v <= hi) return int(v);
  } catch (const std::exception&) {
  }
  throw Error(option + ": expected an integer in [" + std::to_string(lo) + ", " +
              std::to_string(hi) + "], got \"" + s + "\"");
}

std::vector<int> parse_int_list(const std::string& option, const std::string& s, size_t count,
                                char sep, int lo, int hi) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, sep)) out.push_back(parse_int(option, part, lo, hi));
  if (out.size() != count)
    throw Error(option + ": expected " + std::to_string(count) + " integers, got \"" + s + "\"");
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
  if (o.count("--light-resolution"))
    scene.quality.light_resolution = parse_int("--light-resolution", o["--light-resolution"], 2, 8192);
  if (o.count("--early-termination")) {
    const std::string& v = o["--early-termination"];
    if (v != "on" && v != "off") throw Error("--early-termination: expected on or off");
    scene.quality.early_termination = v == "on";
  }
  if (o.count("--tf-table-size"))
    scene.quality.tf_table_size = parse_int("--tf-table-size", o["--tf-table-size"], 2, 65536);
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

int run_render(int argc, char** argv) {
  auto o = parse_options(argc, argv, 2);
  dtvr::Scene scene = o.count("--scene") ? dtvr::load_scene_file(o["--scene"]) : dtvr::default_scene();
  apply_overrides(scene, o);
  const std::string out = o.count("--out") ? o["--out"] : "dtvr.png";
  {  // check what can be checked before spending time on the render
    std::string ext = std::filesystem::path(out).extension().string();
    for (char& c : ext) c = char(std::tolower(c));
    if (ext != ".exr" && ext != ".png")
      throw Error(out + ": unsupported image extension (use .exr or .png)");
    check_output_folder(out);
    if (o.count("--stats")) check_output_folder(o["--stats"]);
  }
  dtvr::RenderOptions options;
  if (o.count("--method")) options.method = dtvr::parse_method(o["--method"]);
  if (o.count("--device")) options.distributed.devices = o["--device"];
  if (o.count("--reference-step"))
    options.reference_eye_step = options.reference_light_step =
        parse_double("--reference-step", o["--reference-step"]);
  if (o.count("--local-size")) {
    auto l = parse_int_list("--local-size", o["--local-size"], 2, ',', 1, 1024);
    options.distributed.brick.local_x = l[0];
    options.distributed.brick.local_y = l[1];
  }
  options.distributed.brick.count_samples = o.count("--stats") > 0;

  const dtvr::Volume volume = dtvr::load_volume(scene.volume);
  dtvr::resolve_scene(scene, volume);
  dtvr::RenderResult result = dtvr::render(scene, volume, options);
  dtvr::write_image(result.image, scene.image.background, out);
  if (o.count("--stats")) {
    result.stats["image"] = out;
    result.stats["width"] = scene.image.width;
    result.stats["height"] = scene.image.height;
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

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string command = argc > 1 ? argv[1] : "";
    if (command == "render") return run_render(argc, argv);
    if (command == "devices") return run_devices();
    if (command == "--help" || command == "-h" || command == "help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    std::fputs(kUsage, stderr);
    std::fprintf(stderr, "dtvr: error: %s\n",
                 command.empty() ? "no command given" : ("unknown command " + command).c_str());
    return 2;
  } catch (const dtvr::Error& e) {
    std::fprintf(stderr, "dtvr: error: %s\n", e.what());
  } catch (const cl::Error& e) {
    std::fprintf(stderr, "dtvr: error: %s\n", dtvr::cl_error_text(e).c_str());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "dtvr: error: out of host memory\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dtvr: error: %s\n", e.what());
  }
  return 1;
}
