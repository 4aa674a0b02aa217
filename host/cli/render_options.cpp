#include "host/cli/render_options.h"

#include <algorithm>
#include <stdexcept>

#include "comm/compositing.h"
#include "comm/wire_format.h"

namespace dtvr {

namespace {

using V = OptionValue;

// Overrides of scene keys (SPEC §4).
std::vector<OptionSpec> scene_overrides() {
  return {
      {"--bricks", "X,Y,Z", read::integers(3, ',', 1, 1 << 16), "distribution.bricks", "",
       [](const V& v, Scene& s) {
         const auto& b = std::get<std::vector<int>>(v);
         s.distribution.bricks = {b[0], b[1], b[2]};
         s.distribution.given = true;
       }},
      {"--slice-spacing", "S|auto", read::positive_or_auto(), "quality.slice_spacing", "",
       [](const V& v, Scene& s) { s.quality.slice_spacing = std::get<double>(v); }},
      {"--light-resolution", "N", read::integer(2, 8192), "quality.light_resolution", "",
       [](const V& v, Scene& s) {
         s.quality.light_resolution = std::get<int>(v);
         s.quality.light_resolution_given = true;
       }},
      {"--error-target", "E", read::number_between(0, 1), "quality.error_target",
       "RMS error to aim for;\npicks auto spacing and light resolution from a pilot",
       [](const V& v, Scene& s) { s.quality.error_target = std::get<double>(v); }},
      {"--early-termination", "on|off", read::on_off(), "quality.early_termination", "",
       [](const V& v, Scene& s) { s.quality.early_termination = std::get<bool>(v); }},
      {"--tf-table-size", "N", read::integer(2, 65536), "quality.tf_table_size", "",
       [](const V& v, Scene& s) { s.quality.tf_table_size = std::get<int>(v); }},
      {"--preintegrated", "on|off", read::on_off(), "quality.preintegrated", "",
       [](const V& v, Scene& s) { s.quality.preintegrated = std::get<bool>(v); }},
      {"--sub-samples", "N", read::integer(1, 16), "quality.sub_samples", "",
       [](const V& v, Scene& s) { s.quality.sub_samples = std::get<int>(v); }},
      {"--size", "WxH", read::integers(2, 'x', 1, 16384), "image.width and image.height", "",
       [](const V& v, Scene& s) {
         const auto& wh = std::get<std::vector<int>>(v);
         s.image.width = wh[0];
         s.image.height = wh[1];
       }},
  };
}

// What renders and where: the method and its devices.
std::vector<OptionSpec> method_settings() {
  return {
      {"--method", "slicing|lightvolume|reference", read::checked_by([](const std::string& s) { parse_method(s); }),
       "",
       "half-angle slicing on OpenCL (default), ray casting\n"
       "with a 3D light volume on one OpenCL device (one\n"
       "process; step = slice spacing), or the CPU reference\n"
       "integrator of SPEC section 2",
       nullptr, [](const V& v, RenderOptions& o) { o.method = parse_method(std::get<std::string>(v)); }},
      {"--light-volume-resolution", "N", read::integer(2, 16384), "",
       "lightvolume: texels per side of the light volume\n"
       "(default: one per voxel, at most the light resolution)",
       nullptr, [](const V& v, RenderOptions& o) { o.light_volume_resolution = std::get<int>(v); }},
      {"--reference-step", "H", read::number(), "", "reference integrator step along eye and light rays",
       nullptr,
       [](const V& v, RenderOptions& o) { o.reference_eye_step = o.reference_light_step = std::get<double>(v); }},
      {"--device", "D", read::text(), "",
       "device index or name substring (see `dtvr devices`);\n"
       "a comma-separated list uses several devices",
       nullptr, [](const V& v, RenderOptions& o) { o.distributed.devices = std::get<std::string>(v); }},
  };
}

// The slice kernels' launch and storage.
std::vector<OptionSpec> kernel_settings() {
  return {
      {"--local-size", "X,Y", read::integers(2, ',', 1, 1024), "",
       "work-group size of the slice kernels, in pixels (default:\n"
       "the device's tuning file, else 16,8; see dtvr-micro tune)",
       nullptr,
       [](const V& v, RenderOptions& o) {
         const auto& l = std::get<std::vector<int>>(v);
         o.distributed.brick.local_x = l[0];
         o.distributed.brick.local_y = l[1];
       }},
      {"--vector-width", "N", read::integer(1, 16), "",
       "pixels per work-item: 4, 8, 16 (explicit vectors) or 1\n"
       "(scalar); default 16 on CPU devices, 1 elsewhere",
       nullptr, [](const V& v, RenderOptions& o) { o.distributed.brick.vector_width = std::get<int>(v); }},
      {"--skip-empty", "on|off", read::on_off(), "", "empty-space skipping by 8^3 cells (default on; exact)",
       nullptr, [](const V& v, RenderOptions& o) { o.distributed.brick.skip_empty = std::get<bool>(v); }},
      {"--buffer-precision", "P", read::one_of({"float32", "float16"}), "",
       "eye and light buffers as float32 (default) or float16", nullptr,
       [](const V& v, RenderOptions& o) { o.distributed.brick.half_buffers = std::get<std::string>(v) == "float16"; }},
  };
}

// How bricks are spread over devices and ranks and their results brought together.
std::vector<OptionSpec> distribution_settings() {
  return {
      {"--compositing", "S",
       read::checked_by([](const std::string& s) { parse_composite_strategy(s); }), "",
       "auto (default: root up to 6 framelets, then binary-swap for\n"
       "powers of two, else direct), direct, pipeline (the paper's),\n"
       "binary-swap or root (every framelet to the root: one exchange)", nullptr,
       [](const V& v, RenderOptions& o) {
         o.distributed.strategy = parse_composite_strategy(std::get<std::string>(v));
       }},
      {"--wire", "F", read::checked_by([](const std::string& s) { parse_wire_format(s); }), "",
       "shadow maps and framelets on the wire: sparse (default;\n"
       "lossless, only non-empty pixels), dense or sparse16 (half)",
       nullptr, [](const V& v, RenderOptions& o) { o.distributed.wire = parse_wire_format(std::get<std::string>(v)); }},
      {"--display-rank", "on|off", read::on_off(), "", "rank 0 renders no brick, only shows (needs >= 2 ranks)",
       nullptr, [](const V& v, RenderOptions& o) { o.distributed.display_rank = std::get<bool>(v); }},
      {"--device-memory-mb", "M", read::integer(1, 1 << 20), "",
       "cap on brick voxels resident per device (streams bricks)", nullptr,
       [](const V& v, RenderOptions& o) { o.distributed.device_memory_cap = size_t(std::get<int>(v)) << 20; }},
      {"--host-memory-mb", "M", read::integer(1, 1 << 24), "",
       "cap on voxels a rank holds in host memory, CPU devices'\nbuffers included (streams bricks from the file)", nullptr,
       [](const V& v, RenderOptions& o) { o.distributed.host_memory_cap = size_t(std::get<int>(v)) << 20; }},
      {"--calibrate", "on|off", read::on_off(), "", "map bricks by measured device speed (default on)", nullptr,
       [](const V& v, RenderOptions& o) { o.distributed.calibrate = std::get<bool>(v); }},
      {"--scattering-split", "exact|local",
       read::one_of({"exact", "local"}), "",
       "translucency across bricks: exact (default; with spread each\nbrick sweeps the light from the volume's start) or local\n(each brick's scattered light alone: seams)",
       nullptr, [](const V& v, RenderOptions& o) { o.distributed.local_scattering = std::get<std::string>(v) == "local"; }},
  };
}

}  // namespace

const std::vector<OptionSpec>& render_options() {
  static const std::vector<OptionSpec> all =
      concat(concat(concat(method_settings(), scene_overrides()), kernel_settings()), distribution_settings());
  return all;
}

std::vector<OptionSpec> render_options(const std::vector<std::string>& names) {
  std::vector<OptionSpec> out;
  for (const std::string& n : names) {
    const auto& all = render_options();
    const auto it = std::find_if(all.begin(), all.end(), [&](const OptionSpec& s) { return s.name == n; });
    if (it == all.end()) throw std::logic_error("render_options: no option " + n);
    out.push_back(*it);
  }
  return out;
}

}  // namespace dtvr
