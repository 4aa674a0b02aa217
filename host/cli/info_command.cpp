#include "host/cli/info_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "host/cli/job_split.h"
#include "host/cli/render_options.h"
#include "host/core/error.h"
#include "host/core/histogram.h"
#include "host/io/data_root.h"
#include "host/io/scene_file.h"
#include "host/io/volume_io.h"

namespace dtvr {

namespace {

constexpr int kHistogramRows = 16;
constexpr int kBarWidth = 40;

// What the report is about: the volume, and where it and its TF range came from.
struct Subject {
  std::string source;
  VolumeDesc desc;
  Scene scene;  // a scene file's (its split and light), else the defaults with no split named
  Volume volume;
};

const OptionSpec& bricks_option() {
  static const OptionSpec spec = [] {
    for (const OptionSpec& s : render_options())
      if (s.name == "--bricks") return s;
    throw Error("render_options: no --bricks");
  }();
  return spec;
}

// A scene (.json) names its volume; anything else is a volume file.
Subject load_subject(const std::string& target, const OptionValues& o) {
  Subject s;
  s.source = target;
  const std::string ext = std::filesystem::path(target).extension().string();
  if (ext == ".json") {
    s.scene = load_scene_file(target);
    s.desc = s.scene.volume;
  } else {
    s.desc.file = expand_data_root(target);
  }
  // Left in its file where the format allows: the report reads it slab by slab, as the
  // ranks of a job would, so that a volume larger than memory can be planned for.
  VolumeLoading loading;
  loading.residency = VoxelResidency::OnDemand;
  s.volume = load_volume(s.desc, loading);
  if (o.has("--bricks")) {
    const std::vector<int> b = o.get<std::vector<int>>("--bricks", {});
    s.scene.distribution.bricks = {b[0], b[1], b[2]};
    s.scene.distribution.given = true;
  }
  return s;
}

// "4.0 KiB", "8.0 MiB", "1.5 GiB".
std::string bytes_text(uint64_t bytes) {
  const char* unit = "KiB";
  double value = double(bytes) / 1024.0;
  for (const char* larger : {"MiB", "GiB", "TiB"})
    if (value >= 1024.0) {
      value /= 1024.0;
      unit = larger;
    }
  char text[64];
  std::snprintf(text, sizeof text, "%.1f %s", value, unit);
  return text;
}

// Where the TF's value range came from (SPEC §1 defaults unless the scene gives one).
const char* range_origin(const Subject& s) {
  if (s.desc.range) return "the scene's volume.range";
  if (s.volume.type == VoxelType::UInt8) return "SPEC 1: the whole uint8 range";
  return "SPEC 1: the data's min and max";
}

void print_volume(const Subject& s) {
  const Volume& v = s.volume;
  double lo = 0, hi = 0;
  v.min_max(lo, hi);
  std::printf("volume:   %s\n", s.source.c_str());
  std::printf("dims:     %d x %d x %d (%zu voxels)\n", v.dims.x, v.dims.y, v.dims.z, v.voxel_count());
  std::printf("spacing:  %g x %g x %g (extent %g x %g x %g)\n", v.spacing.x, v.spacing.y, v.spacing.z,
              v.extent().x, v.extent().y, v.extent().z);
  std::printf("type:     %s\n", voxel_type_name(v.type));
  std::printf("values:   min %g, max %g\n", lo, hi);
  std::printf("TF range: [%g, %g] (%s)\n", v.range_lo, v.range_hi, range_origin(s));
}

// One row a bin, the bar's length log-scaled so that sparse bins still show.
void print_histogram(const Volume& v) {
  const std::vector<uint64_t> counts = tf_histogram(v, kHistogramRows);
  uint64_t most = 1;
  for (uint64_t c : counts) most = std::max(most, c);
  std::printf("histogram of TF coordinates (voxels a bin, log scale):\n");
  for (int b = 0; b < kHistogramRows; ++b) {
    const double x0 = double(b) / kHistogramRows, x1 = double(b + 1) / kHistogramRows;
    const uint64_t c = counts[size_t(b)];
    const int bar = c == 0 ? 0 : std::max(1, int(std::lround(kBarWidth * std::log1p(double(c)) / std::log1p(double(most)))));
    std::printf("  %.3f-%.3f  %-*s %llu\n", x0, x1, kBarWidth, std::string(size_t(bar), '#').c_str(),
                static_cast<unsigned long long>(c));
  }
}

uint64_t voxel_bytes(const Volume& v) { return uint64_t(v.voxel_count()) * voxel_type_size(v.type); }

void print_memory(const Volume& v) {
  const JobSplit whole = split_job(v, {1, 1, 1}, 1);
  std::printf("memory:   %s of voxels (%s a voxel); %s on one device (%s a voxel)\n", bytes_text(voxel_bytes(v)).c_str(),
              voxel_type_name(v.type), bytes_text(whole.ranks[0].device_bytes).c_str(), device_voxel_type(v.type));
  std::printf("reading:  %s\n",
              v.resident()          ? "whole, into every rank's host memory (the format cannot be read box by box)"
              : v.source->streamed() ? "one pass over the gzip stream: each rank decodes it once and keeps only its own bricks"
                                     : "brick by brick: each rank reads only its own bricks from the file");
}

void print_split(const Subject& s, int ranks) {
  // What dtvr render on `ranks` ranks of one device each would use.
  const bool given = s.scene.distribution.given;
  const JobSplit plan = split_job(s.volume, automatic_bricks(s.scene, s.volume.dims, ranks, false), ranks);
  std::printf("ranks:    %d, bricks %d,%d,%d (%s); each brick's device buffer holds a ghost layer\n", ranks,
              plan.counts.x, plan.counts.y, plan.counts.z, given ? "given" : "suggested");
  if (s.volume.resident())
    std::printf("  host memory per rank: %s (every rank loads the whole volume)\n", bytes_text(voxel_bytes(s.volume)).c_str());
  else
    std::printf("  host memory per rank: %s; a CPU device's buffers are host memory\n",
                s.volume.source->streamed() ? "its bricks, kept decoded" : "its bricks while they are read");
  for (size_t r = 0; r < plan.ranks.size(); ++r) {
    const RankShare& share = plan.ranks[r];
    std::string ids;
    for (int b : share.bricks) ids += (ids.empty() ? "" : ",") + std::to_string(b);
    std::printf("  rank %zu: bricks [%s], %.1f%% of the voxels, %s on its device\n", r, ids.c_str(),
                100.0 * double(share.owned_voxels) / double(s.volume.voxel_count()),
                bytes_text(share.device_bytes).c_str());
  }
}

}  // namespace

const std::vector<OptionSpec>& info_options() {
  static const std::vector<OptionSpec> specs = {
      {"--np", "N", read::integer(1, 65536), "", "the ranks to plan for: the brick split and each\nrank's share"},
      bricks_option(),
  };
  return specs;
}

int run_info(int argc, char** argv, const Session& session) {
  if (argc < 3 || std::string(argv[2]).rfind("--", 0) == 0)
    throw Error("info: name a volume file or a scene file (dtvr info FILE|SCENE [--np N] [--bricks X,Y,Z])");
  if (session.rank != 0) return 0;  // the report is rank 0's; the others need nothing loaded
  const OptionValues o = parse_options(info_options(), arguments(argc, argv, 3), "dtvr");
  const Subject s = load_subject(argv[2], o);
  print_volume(s);
  print_histogram(s.volume);
  print_memory(s.volume);
  if (o.has("--np") || s.scene.distribution.given) print_split(s, o.get<int>("--np", 1));
  return 0;
}

}  // namespace dtvr
