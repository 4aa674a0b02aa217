// The NRRD header (.nrrd attached, .nhdr detached), parsed by hand: teem is a heavy
// dependency for the few fields a 3D scalar volume needs. Every failure is a one-line
// dtvr::Error naming the file and the header line.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "host/core/volume.h"

namespace dtvr {

enum class Encoding { Raw, Gzip };  // how the voxel bytes are stored in the file

struct NrrdHeader {
  std::optional<VoxelType> type;
  std::optional<long long> dimension;
  std::vector<long long> sizes;
  std::optional<bool> big_endian;
  std::optional<Encoding> encoding;
  std::optional<glm::dvec3> spacings;          // "spacings", absolute values
  std::optional<glm::dvec3> direction_lengths;  // diagonal of "space directions", absolute
  std::string data_file;
  long long line_skip = 0;
  long long byte_skip = 0;
  uint64_t data_offset = 0;  // first byte after the blank line ending an attached header
  bool ended = false;        // a blank line ended the header
};

// Reads the header of `path` (at most its first MiB). Fields that do not change how a
// volume renders (space, space origin, kinds, content, units, ...) are ignored.
NrrdHeader read_nrrd_header(const std::string& path);

}  // namespace dtvr
