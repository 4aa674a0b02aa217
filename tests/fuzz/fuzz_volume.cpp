// Fuzz target: every volume reader through load_volume (volume_io.h), on a file written
// to a temporary folder. The first byte picks the reader:
//   0: .raw   bytes 1-12 dims (3 little-endian int32), 13 type, 14 endian; the rest is the file
//   1: .nrrd  the rest is the file (attached header, raw or gzip voxels)
//   2: .nhdr  the rest up to the first NUL is the header, after it data.raw (its data file)
//   3: procedural  bytes 1-12 dims, 13 picks the volume
//   4: .nii   the rest is the file (NIfTI-1 or -2 header, extensions, voxels)
//   5: .nii.gz the rest, gzip-compressed here, is the file: the header parser sees the
//             fuzzer's bytes rather than a stream the fuzzer would rarely get right
//   6: DICOM  the rest is the one slice of a series folder (GDCM's parser and pixel
//             decoders, then dtvr's checks of the header)
//   7: DICOM  two slices: bytes 1-2 the length n of the first (little-endian), the next n
//             bytes that slice, the rest the second (the checks between slices)
// A rejection must be a dtvr::Error. An accepted volume must hold exactly
// dims.x * dims.y * dims.z voxels (computed without overflow): a reader that sizes or
// checks the data by a wrapped product returns fewer bytes than the dims promise.
// Run with -malloc_limit_mb: the readers must check sizes against the file before they
// allocate, so a tiny input never asks for gigabytes.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <zlib.h>

#include "host/core/error.h"
#include "host/io/procedural.h"
#include "host/io/volume_io.h"
#include "tests/fuzz/fuzz_folder.h"

namespace fs = std::filesystem;

namespace {

const fs::path& folder() {
  static const dtvr::fuzz::ProcessFolder dir("dtvr_fuzz_volume");
  return dir.path;
}

std::string write(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = (folder() / name).string();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

// Writes `data` gzip-compressed (zlib's gz* calls write the gzip framing).
std::string write_gzip(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = (folder() / name).string();
  gzFile f = gzopen(path.c_str(), "wb1");
  if (size) gzwrite(f, data, unsigned(size));
  gzclose(f);
  return path;
}

// A series folder of one or two slice files, emptied of the previous input's.
std::string write_series(const uint8_t* data, size_t size, bool two_slices) {
  const fs::path dir = folder() / "series";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  size_t first = size;
  if (two_slices && size >= 2) {
    first = std::min(size - 2, size_t(data[0]) | size_t(data[1]) << 8);
    data += 2;
    size -= 2;
  }
  write("series/a.dcm", data, first);
  if (two_slices) write("series/b.dcm", data + first, size - first);
  return dir.string();
}

glm::ivec3 read_dims(const uint8_t* p) {
  int32_t d[3];
  std::memcpy(d, p, sizeof d);
  return {d[0], d[1], d[2]};
}

double exact_voxels(const glm::ivec3& d) { return double(d.x) * double(d.y) * double(d.z); }

dtvr::VolumeDesc describe(const uint8_t* data, size_t size) {
  dtvr::VolumeDesc desc;
  const uint8_t mode = data[0] % 8;
  if (mode == 6 || mode == 7) desc.file = write_series(data + 1, size - 1, mode == 7);
  if (mode == 1) desc.file = write("v.nrrd", data + 1, size - 1);
  if (mode == 4) desc.file = write("v.nii", data + 1, size - 1);
  if (mode == 5) desc.file = write_gzip("v.nii.gz", data + 1, size - 1);
  if (mode == 2) {
    const auto* nul = static_cast<const uint8_t*>(std::memchr(data + 1, 0, size - 1));
    const size_t header = nul ? size_t(nul - data - 1) : size - 1;
    desc.file = write("v.nhdr", data + 1, header);
    write("data.raw", data + 1 + header + (nul ? 1 : 0), size - 1 - header - (nul ? 1 : 0));
  }
  if ((mode == 0 || mode == 3) && size >= 15) {
    desc.dims = read_dims(data + 1);
    if (mode == 0) {
      desc.type = dtvr::VoxelType(data[13] % 4);
      desc.big_endian = data[14] & 1;
      desc.file = write("v.raw", data + 15, size - 15);
    } else {
      const auto names = dtvr::procedural_names();
      desc.procedural = names[data[13] % names.size()];
    }
  }
  return desc;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  // DTVR_FUZZ_SKIP_DICOM leaves the DICOM modes out (a campaign on the other readers).
  static const bool skip_dicom = std::getenv("DTVR_FUZZ_SKIP_DICOM") != nullptr;
  if (skip_dicom && data[0] % 8 >= 6) return 0;
  // A DICOM campaign sets DTVR_FUZZ_ONLY_DICOM: inputs whose mode byte mutated away from
  // 6 or 7 then cost nothing (docs/reliability.md).
  static const bool only_dicom = std::getenv("DTVR_FUZZ_ONLY_DICOM") != nullptr;
  if (only_dicom && data[0] % 8 < 6) return 0;
  const dtvr::VolumeDesc desc = describe(data, size);
  if (desc.file.empty() && desc.procedural.empty()) return 0;
  // Generating a valid procedural volume of up to 2^30 voxels is legal but slow; only
  // small ones are generated, and any over the 2^30 limit must be refused.
  const bool over_limit = desc.dims && exact_voxels(*desc.dims) > std::ldexp(1.0, 30);
  if (!desc.procedural.empty() && !over_limit && exact_voxels(*desc.dims) > 1 << 16) return 0;
  try {
    const dtvr::Volume v = dtvr::load_volume(desc);
    if (over_limit) std::abort();
    if (double(v.bytes.size()) != exact_voxels(v.dims) * double(dtvr::voxel_type_size(v.type))) std::abort();
    if (!(v.range_lo <= v.range_hi)) std::abort();
  } catch (const dtvr::Error&) {
  }
  return 0;
}
