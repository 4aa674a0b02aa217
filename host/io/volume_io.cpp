// Loading a volume as the scene describes it (SPEC §1, §4): a .raw file (dims and type
// from the scene), a NRRD file (.nrrd with attached header, .nhdr with a detached one;
// raw or gzip encoding) or a procedural volume. Whatever the source, the voxels end up in
// host byte order, the scene's dims/type are checked against the file's, and the scene's
// spacing and range override the file's.
//
// The NRRD header is parsed by hand: teem is a heavy dependency for the few header fields
// a 3D scalar volume needs. Every failure is a one-line dtvr::Error naming the file; sizes
// are checked before anything is read or allocated, so malformed files cannot crash us.
#include "host/io/volume_io.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <optional>
#include <sstream>
#include <string_view>

#include "host/core/error.h"
#include "host/io/procedural.h"

namespace dtvr {
namespace {

namespace fs = std::filesystem;

// Far above any volume we could render, and low enough that a byte count (at most
// 4 bytes a voxel) never overflows 64 bits.
constexpr uint64_t kMaxVoxels = uint64_t(1) << 34;
// A NRRD header is a few hundred bytes; a first MiB without a blank line is not one.
constexpr size_t kMaxHeaderBytes = size_t(1) << 20;
// zlib counts bytes in 32-bit uInt, so large buffers go through it in chunks.
constexpr size_t kZlibChunk = size_t(1) << 30;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw Error(path + ": " + what);
}

std::string dims_text(const glm::ivec3& d) {
  return "[" + std::to_string(d.x) + "," + std::to_string(d.y) + "," + std::to_string(d.z) + "]";
}

std::string vec_text(const glm::dvec3& v) {
  std::ostringstream s;
  s << "[" << v.x << "," << v.y << "," << v.z << "]";
  return s.str();
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(std::string_view s) {
  const char* ws = " \t\r\n";
  const size_t b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return "";
  return std::string(s.substr(b, s.find_last_not_of(ws) - b + 1));
}

std::vector<std::string> split_whitespace(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

// Quoted text for messages: bounded and printable, since a "header line" of a damaged
// file can be binary garbage.
std::string shown(std::string_view s) {
  std::string out = "'";
  for (size_t i = 0; i < s.size() && i < 60; ++i)
    out += std::isprint(static_cast<unsigned char>(s[i])) ? s[i] : '?';
  if (s.size() > 60) out += "...";
  return out + "'";
}

// Locale-independent number parsing that must consume the whole token.
bool parse_int(std::string_view s, long long& out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_double(std::string_view s, double& out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// ---------------------------------------------------------------- bytes and files

bool host_is_big_endian() {
  const uint16_t one = 1;
  uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

void swap_bytes(std::vector<uint8_t>& bytes, size_t width) {
  if (width < 2) return;
  for (size_t i = 0; i + width <= bytes.size(); i += width)
    std::reverse(bytes.begin() + i, bytes.begin() + i + width);
}

void to_host_order(std::vector<uint8_t>& bytes, VoxelType type, bool big_endian) {
  if (big_endian != host_is_big_endian()) swap_bytes(bytes, voxel_type_size(type));
}

// Checks dims before anything is sized from them; `context` prefixes the message.
uint64_t checked_voxel_count(const glm::ivec3& dims, const std::string& context) {
  if (dims.x < 1 || dims.y < 1 || dims.z < 1)
    throw Error(context + "dims " + dims_text(dims) + " must all be at least 1");
  const uint64_t n = uint64_t(dims.x) * uint64_t(dims.y) * uint64_t(dims.z);
  if (n > kMaxVoxels)
    throw Error(context + "dims " + dims_text(dims) + " give " + std::to_string(n) +
                " voxels, more than the 2^34 supported");
  return n;
}

uint64_t file_size_or_fail(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) fail(path, "no such file");
  if (fs::is_directory(st)) fail(path, "is a directory, not a volume file");
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) fail(path, "cannot read its size (" + ec.message() + ")");
  return size;
}

// Reads exactly `count` bytes at `offset`; the caller has checked that they exist.
std::vector<uint8_t> read_bytes(const std::string& path, uint64_t offset, uint64_t count) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open for reading");
  std::vector<uint8_t> out(count);
  in.seekg(std::streamoff(offset));
  in.read(reinterpret_cast<char*>(out.data()), std::streamsize(count));
  if (uint64_t(in.gcount()) != count)
    fail(path, "read failed after " + std::to_string(in.gcount()) + " of " +
                   std::to_string(count) + " bytes");
  return out;
}

std::string byte_count_mismatch(uint64_t expected, uint64_t found, const char* what) {
  return "expected " + std::to_string(expected) + " bytes of " + what + ", found " +
         std::to_string(found) + (found < expected ? " (truncated?)" : " (too many)");
}

// Inflates a gzip or zlib stream (windowBits 15+32 detects which) into exactly `expected`
// bytes. Concatenated gzip members, as written by pigz and friends, are followed.
std::vector<uint8_t> inflate_exactly(const std::string& path, const std::vector<uint8_t>& in,
                                     uint64_t expected) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) fail(path, "cannot initialise zlib");
  std::vector<uint8_t> out(expected);
  uint8_t overflow;  // one byte of room to notice data beyond `expected`
  size_t fed = 0;    // input bytes handed to zlib so far
  uint64_t produced = 0;
  bool ended = false;  // a stream end was seen: the gzip trailer (CRC, length) checked out
  std::string error;
  for (;;) {
    if (zs.avail_in == 0 && fed < in.size()) {
      zs.next_in = const_cast<Bytef*>(in.data() + fed);
      zs.avail_in = uInt(std::min(in.size() - fed, kZlibChunk));
      fed += zs.avail_in;
    }
    const bool room = produced < expected;
    zs.next_out = room ? out.data() + produced : &overflow;
    zs.avail_out = room ? uInt(std::min<uint64_t>(expected - produced, kZlibChunk)) : 1;
    const uInt before = zs.avail_out;
    const int ret = inflate(&zs, Z_NO_FLUSH);
    const uInt made = before - zs.avail_out;
    if (!room && made > 0) {
      error = "gzip data hold more than the " + std::to_string(expected) + " bytes expected";
      break;
    }
    produced += made;
    const bool input_left = zs.avail_in > 0 || fed < in.size();
    if (ret == Z_STREAM_END) {
      ended = true;
      if (produced == expected || !input_left) break;
      ended = false;
      if (inflateReset(&zs) != Z_OK) { error = "cannot reset zlib"; break; }
      continue;
    }
    if (ret == Z_BUF_ERROR && !input_left) break;  // stream cut short: counted below
    if (ret != Z_OK) {
      error = std::string("corrupt gzip data (") + (zs.msg ? zs.msg : "zlib error") + ")";
      break;
    }
  }
  inflateEnd(&zs);
  if (!error.empty()) fail(path, error);
  if (produced != expected) fail(path, byte_count_mismatch(expected, produced, "decompressed data"));
  if (!ended) fail(path, "gzip data end before their trailer (truncated?)");
  return out;
}

enum class Encoding { Raw, Gzip };

// Where a volume's voxel bytes are, and how they are stored.
struct DataLocation {
  std::string path;
  uint64_t offset = 0;  // first byte after an attached header and any skipped lines
  Encoding encoding = Encoding::Raw;
  long long byte_skip = 0;  // NRRD "byte skip"; -1: the data are the last bytes (raw only)
};

// The voxel bytes, still in the file's byte order. The byte count must match exactly:
// a mismatch means wrong dims or type, which would otherwise render as noise.
std::vector<uint8_t> read_voxel_bytes(const DataLocation& loc, uint64_t expected) {
  const uint64_t size = file_size_or_fail(loc.path);
  if (loc.offset > size) fail(loc.path, "ends before its voxel data");
  if (loc.encoding == Encoding::Gzip) {
    if (loc.byte_skip < 0) fail(loc.path, "byte skip: -1 is only allowed with raw encoding");
    const uint64_t skip = uint64_t(loc.byte_skip);
    std::vector<uint8_t> data =
        inflate_exactly(loc.path, read_bytes(loc.path, loc.offset, size - loc.offset), skip + expected);
    data.erase(data.begin(), data.begin() + std::ptrdiff_t(skip));
    return data;
  }
  uint64_t start = loc.offset + uint64_t(std::max(loc.byte_skip, 0LL));
  if (loc.byte_skip == -1) {
    if (size - loc.offset < expected)
      fail(loc.path, byte_count_mismatch(expected, size - loc.offset, "voxel data"));
    start = size - expected;
  }
  const uint64_t found = start > size ? 0 : size - start;
  if (found != expected) fail(loc.path, byte_count_mismatch(expected, found, "voxel data"));
  return read_bytes(loc.path, start, expected);
}

// Skips `lines` newline-terminated lines from loc.offset (NRRD "line skip").
void skip_lines(DataLocation& loc, long long lines) {
  if (lines <= 0) return;
  std::ifstream in(loc.path, std::ios::binary);
  if (!in) fail(loc.path, "cannot open for reading");
  in.seekg(std::streamoff(loc.offset));
  for (long long i = 0; i < lines; ++i) {
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    if (!in) fail(loc.path, "line skip: the file has fewer than " + std::to_string(lines) + " lines");
  }
  loc.offset = uint64_t(in.tellg());
}

// ---------------------------------------------------------------- NRRD header

std::optional<VoxelType> nrrd_type(const std::string& value) {
  // NRRD's spellings of the four types we store, after lower-casing and collapsing spaces.
  static const std::pair<const char*, VoxelType> kNames[] = {
      {"uchar", VoxelType::UInt8},           {"unsigned char", VoxelType::UInt8},
      {"uint8", VoxelType::UInt8},           {"uint8_t", VoxelType::UInt8},
      {"short", VoxelType::Int16},           {"short int", VoxelType::Int16},
      {"signed short", VoxelType::Int16},    {"signed short int", VoxelType::Int16},
      {"int16", VoxelType::Int16},           {"int16_t", VoxelType::Int16},
      {"ushort", VoxelType::UInt16},         {"unsigned short", VoxelType::UInt16},
      {"unsigned short int", VoxelType::UInt16}, {"uint16", VoxelType::UInt16},
      {"uint16_t", VoxelType::UInt16},       {"float", VoxelType::Float32},
  };
  std::string key;
  for (const std::string& w : split_whitespace(lower(value))) key += (key.empty() ? "" : " ") + w;
  for (const auto& [name, type] : kNames)
    if (key == name) return type;
  return std::nullopt;
}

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

// "(a,b,c) (d,e,f) (g,h,i)" -> the absolute diagonal; anything but 3 axis-aligned vectors
// is an error (rotated or sheared grids are not rendered correctly by a box renderer).
glm::dvec3 parse_space_directions(const std::string& value, const std::string& where) {
  std::vector<glm::dvec3> vectors;
  size_t i = 0;
  for (;;) {
    i = value.find_first_not_of(" \t", i);
    if (i == std::string::npos) break;
    if (value.compare(i, 4, "none") == 0)
      throw Error(where + "'none' is for non-spatial axes; all 3 axes of a volume need a direction");
    const size_t close = value.find(')', i);
    if (value[i] != '(' || close == std::string::npos)
      throw Error(where + "expected vectors like (1,0,0), got " + shown(value));
    std::vector<double> comps;
    std::istringstream parts(value.substr(i + 1, close - i - 1));
    for (std::string c; std::getline(parts, c, ',');) {
      double d;
      if (!parse_double(trim(c), d) || !std::isfinite(d))
        throw Error(where + "bad vector component " + shown(c));
      comps.push_back(d);
    }
    if (comps.size() != 3) throw Error(where + "expected 3 components a vector, got " + shown(value));
    vectors.emplace_back(comps[0], comps[1], comps[2]);
    i = close + 1;
  }
  if (vectors.size() != 3) throw Error(where + "expected 3 vectors, got " + shown(value));
  glm::dvec3 diag;
  for (int a = 0; a < 3; ++a) diag[a] = std::abs(vectors[a][a]);
  // Tolerate the rounding noise of writers that compute directions in floating point.
  const double tolerance = 1e-6 * std::max({diag.x, diag.y, diag.z});
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (a != b && std::abs(vectors[a][b]) > tolerance)
        throw Error(where + "only axis-aligned (diagonal) directions are supported, got " +
                    shown(value));
  return diag;
}

glm::dvec3 parse_three_numbers(const std::string& value, const std::string& where) {
  const auto tokens = split_whitespace(value);
  glm::dvec3 v;
  if (tokens.size() != 3) throw Error(where + "expected 3 numbers, got " + shown(value));
  for (int a = 0; a < 3; ++a)
    if (!parse_double(tokens[a], v[a])) throw Error(where + "bad number " + shown(tokens[a]));
  return v;
}

long long parse_one_int(const std::string& value, const std::string& where) {
  long long n;
  if (!parse_int(value, n)) throw Error(where + "expected an integer, got " + shown(value));
  return n;
}

void parse_field(NrrdHeader& h, const std::string& key, const std::string& value,
                 const std::string& where) {
  if (key == "type") {
    h.type = nrrd_type(value);
    if (!h.type)
      throw Error(where + "unsupported NRRD type " + shown(value) +
                  " (supported: uchar/uint8, short/int16, ushort/uint16, float)");
  } else if (key == "dimension") {
    h.dimension = parse_one_int(value, where);
  } else if (key == "sizes") {
    h.sizes.clear();
    for (const std::string& t : split_whitespace(value)) {
      long long n;
      if (!parse_int(t, n) || n < 1 || n > INT_MAX)
        throw Error(where + "expected positive integer sizes, got " + shown(value));
      h.sizes.push_back(n);
    }
  } else if (key == "endian") {
    const std::string v = lower(value);
    if (v != "little" && v != "big") throw Error(where + "expected little or big, got " + shown(value));
    h.big_endian = v == "big";
  } else if (key == "encoding") {
    const std::string v = lower(value);
    if (v == "raw") h.encoding = Encoding::Raw;
    else if (v == "gzip" || v == "gz") h.encoding = Encoding::Gzip;
    else throw Error(where + "unsupported encoding " + shown(value) + " (supported: raw, gzip)");
  } else if (key == "spacings") {
    h.spacings = glm::abs(parse_three_numbers(value, where));
  } else if (key == "space directions") {
    h.direction_lengths = parse_space_directions(value, where);
  } else if (key == "data file" || key == "datafile") {
    const auto tokens = split_whitespace(value);
    if (tokens.empty()) throw Error(where + "empty file name");
    if (tokens[0] == "LIST" || (tokens.size() >= 4 && tokens[0].find('%') != std::string::npos))
      throw Error(where + "multi-file data (LIST or a format pattern) is not supported");
    h.data_file = value;
  } else if (key == "line skip" || key == "lineskip") {
    h.line_skip = parse_one_int(value, where);
    if (h.line_skip < 0) throw Error(where + "must not be negative");
  } else if (key == "byte skip" || key == "byteskip") {
    h.byte_skip = parse_one_int(value, where);
    if (h.byte_skip < -1) throw Error(where + "must be -1 or more");
  }
  // Everything else (space, space origin, kinds, content, units, min/max, ...) does not
  // change how we render; SPEC §4 says the origin is ignored because the box is centred.
}

NrrdHeader read_nrrd_header(const std::string& path) {
  const uint64_t size = file_size_or_fail(path);
  const std::vector<uint8_t> head = read_bytes(path, 0, std::min<uint64_t>(size, kMaxHeaderBytes));
  const std::string_view text(reinterpret_cast<const char*>(head.data()), head.size());
  if (text.substr(0, 7) != "NRRD000")
    fail(path, "not a NRRD file (it must begin with NRRD000x)");
  NrrdHeader h;
  size_t pos = 0;
  for (int number = 1; pos < text.size(); ++number) {
    const size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos && head.size() < size) break;  // cut by kMaxHeaderBytes
    std::string_view line = text.substr(pos, nl == std::string_view::npos ? text.npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string where = path + ": header line " + std::to_string(number) + ": ";
    if (number == 1) {
      if (line.size() != 8 || line.substr(0, 7) != "NRRD000" || line[7] < '1' || line[7] > '9')
        throw Error(path + ": not a NRRD file (the first line must be NRRD000x, got " +
                    shown(line) + ")");
      continue;
    }
    if (line.empty()) {
      h.ended = true;
      h.data_offset = pos;
      break;
    }
    if (line[0] == '#') continue;
    // "key:=value" pairs are free-form metadata; only "field: value" lines matter.
    const size_t field_sep = line.find(": ");
    const size_t pair_sep = line.find(":=");
    if (pair_sep != line.npos && (field_sep == line.npos || pair_sep < field_sep)) continue;
    std::string key, value;
    if (field_sep != line.npos) {
      key = line.substr(0, field_sep);
      value = trim(line.substr(field_sep + 2));
    } else if (line.back() == ':') {
      key = line.substr(0, line.size() - 1);
    } else {
      throw Error(where + "malformed header line " + shown(line) + " (expected 'field: value')");
    }
    key = lower(trim(key));
    parse_field(h, key, value, where + key + ": ");
  }
  if (!h.ended && size > kMaxHeaderBytes && h.data_file.empty())
    fail(path, "no blank line ends the header within its first MiB");
  return h;
}

// Loads a .nrrd (attached header unless it names a data file) or a .nhdr (detached).
Volume load_nrrd(const std::string& path, bool detached) {
  const NrrdHeader h = read_nrrd_header(path);
  const auto missing = [&](const char* field) { fail(path, std::string("missing required field '") + field + "'"); };
  if (!h.type) missing("type");
  if (!h.dimension) missing("dimension");
  if (*h.dimension != 3)
    fail(path, "dimension: " + std::to_string(*h.dimension) + " is not supported (a volume has 3 axes)");
  if (h.sizes.empty()) missing("sizes");
  if (h.sizes.size() != 3)
    fail(path, "sizes: expected 3 sizes for dimension 3, got " + std::to_string(h.sizes.size()));
  if (!h.encoding) missing("encoding");
  if (voxel_type_size(*h.type) > 1 && !h.big_endian)
    fail(path, "missing field 'endian' (required for a multi-byte type)");
  if (h.spacings && h.direction_lengths)
    fail(path, "both 'spacings' and 'space directions' are given (NRRD allows only one)");

  Volume v;
  v.type = *h.type;
  v.dims = glm::ivec3(int(h.sizes[0]), int(h.sizes[1]), int(h.sizes[2]));
  v.spacing = h.spacings ? *h.spacings : h.direction_lengths ? *h.direction_lengths : glm::dvec3(1.0);
  const uint64_t count = checked_voxel_count(v.dims, path + ": sizes: ");

  DataLocation loc;
  loc.encoding = *h.encoding;
  loc.byte_skip = h.byte_skip;
  if (!h.data_file.empty()) {
    fs::path data(h.data_file);
    if (data.is_relative()) data = fs::path(path).parent_path() / data;
    loc.path = data.string();
  } else if (detached) {
    fail(path, "missing field 'data file' (required in a detached .nhdr header)");
  } else if (!h.ended) {
    fail(path, "the header has no blank line before the voxel data (truncated?)");
  } else {
    loc.path = path;
    loc.offset = h.data_offset;
  }
  skip_lines(loc, h.line_skip);
  v.bytes = read_voxel_bytes(loc, count * voxel_type_size(v.type));
  to_host_order(v.bytes, v.type, h.big_endian.value_or(false));
  return v;
}

// A .raw file is bare voxels: the scene supplies dims, type and byte order.
Volume load_raw(const VolumeDesc& desc) {
  const std::string& path = desc.file;
  if (!desc.dims) throw Error("volume.dims: required for a .raw file (" + path + ")");
  if (!desc.type) throw Error("volume.type: required for a .raw file (" + path + ")");
  Volume v;
  v.dims = *desc.dims;
  v.type = *desc.type;
  const uint64_t count = checked_voxel_count(v.dims, "volume.dims: " + path + ": ");
  DataLocation loc;
  loc.path = path;
  v.bytes = read_voxel_bytes(loc, count * voxel_type_size(v.type));
  to_host_order(v.bytes, v.type, desc.big_endian);
  return v;
}

Volume load_source(const VolumeDesc& desc) {
  if (!desc.procedural.empty()) {
    if (!desc.dims) throw Error("volume.dims: required for a procedural volume");
    return make_procedural(desc.procedural, *desc.dims);
  }
  if (desc.file.empty()) throw Error("volume: needs a file or a procedural name");
  const std::string ext = lower(fs::path(desc.file).extension().string());
  if (ext == ".raw") return load_raw(desc);
  if (ext == ".nrrd") return load_nrrd(desc.file, false);
  if (ext == ".nhdr") return load_nrrd(desc.file, true);
  fail(desc.file, "unknown volume format " + shown(ext) + " (expected .raw, .nrrd or .nhdr)");
}

// The scene may restate dims and type; if it does they must agree with the source, since
// a disagreement means the scene was written for another file.
void check_against_scene(const Volume& v, const VolumeDesc& desc, const std::string& source) {
  if (desc.dims && *desc.dims != v.dims)
    throw Error("volume.dims: " + dims_text(*desc.dims) + " disagrees with the file's " +
                dims_text(v.dims) + " (" + source + ")");
  if (desc.type && *desc.type != v.type)
    throw Error(std::string("volume.type: ") + voxel_type_name(*desc.type) +
                " disagrees with the file's " + voxel_type_name(v.type) + " (" + source + ")");
}

void apply_overrides(Volume& v, const VolumeDesc& desc, const std::string& source) {
  if (desc.spacing) v.spacing = *desc.spacing;
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(v.spacing[a]) || v.spacing[a] <= 0.0)
      throw Error((desc.spacing ? "volume.spacing: " : source + ": spacing ") + vec_text(v.spacing) +
                  " must be positive and finite" + (desc.spacing ? " (" + source + ")" : ""));
  if (desc.range) {
    if (!std::isfinite(desc.range->x) || !std::isfinite(desc.range->y))
      throw Error("volume.range: must be finite (" + source + ")");
    v.range_lo = desc.range->x;
    v.range_hi = desc.range->y;
  } else if (v.type == VoxelType::UInt8) {
    v.range_lo = 0.0;  // SPEC §1: 8-bit data map their full range
    v.range_hi = 255.0;
  } else {
    v.min_max(v.range_lo, v.range_hi);
  }
}

}  // namespace

Volume load_volume(const VolumeDesc& desc) {
  const std::string source = desc.procedural.empty() ? desc.file : "procedural " + desc.procedural;
  try {
    Volume v = load_source(desc);
    check_against_scene(v, desc, source);
    apply_overrides(v, desc, source);
    return v;
  } catch (const std::bad_alloc&) {
    throw Error(source + ": not enough memory to load the volume");
  } catch (const std::length_error&) {
    throw Error(source + ": not enough memory to load the volume");
  }
}

}  // namespace dtvr
