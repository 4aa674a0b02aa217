#include "host/io/nrrd_header.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <sstream>
#include <string_view>

#include "host/core/error.h"
#include "host/io/file_bytes.h"
#include "host/io/header_text.h"

namespace dtvr {
namespace {

// A NRRD header is a few hundred bytes; a first MiB without a blank line is not one.
constexpr size_t kMaxHeaderBytes = size_t(1) << 20;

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

// One setter a field, keyed by the field's lower-case name (NRRD allows both spellings
// of the multi-word fields).
using FieldSetter = void (*)(NrrdHeader&, const std::string& value, const std::string& where);

void set_type(NrrdHeader& h, const std::string& value, const std::string& where) {
  h.type = nrrd_type(value);
  if (!h.type)
    throw Error(where + "unsupported NRRD type " + shown(value) +
                " (supported: uchar/uint8, short/int16, ushort/uint16, float)");
}

void set_sizes(NrrdHeader& h, const std::string& value, const std::string& where) {
  h.sizes.clear();
  for (const std::string& t : split_whitespace(value)) {
    long long n;
    if (!parse_int(t, n) || n < 1 || n > INT_MAX)
      throw Error(where + "expected positive integer sizes, got " + shown(value));
    h.sizes.push_back(n);
  }
}

void set_endian(NrrdHeader& h, const std::string& value, const std::string& where) {
  const std::string v = lower(value);
  if (v != "little" && v != "big") throw Error(where + "expected little or big, got " + shown(value));
  h.big_endian = v == "big";
}

void set_encoding(NrrdHeader& h, const std::string& value, const std::string& where) {
  const std::string v = lower(value);
  if (v == "raw") h.encoding = Encoding::Raw;
  else if (v == "gzip" || v == "gz") h.encoding = Encoding::Gzip;
  else throw Error(where + "unsupported encoding " + shown(value) + " (supported: raw, gzip)");
}

void set_data_file(NrrdHeader& h, const std::string& value, const std::string& where) {
  const auto tokens = split_whitespace(value);
  if (tokens.empty()) throw Error(where + "empty file name");
  if (tokens[0] == "LIST" || (tokens.size() >= 4 && tokens[0].find('%') != std::string::npos))
    throw Error(where + "multi-file data (LIST or a format pattern) is not supported");
  h.data_file = value;
}

void set_line_skip(NrrdHeader& h, const std::string& value, const std::string& where) {
  h.line_skip = parse_one_int(value, where);
  if (h.line_skip < 0) throw Error(where + "must not be negative");
}

void set_byte_skip(NrrdHeader& h, const std::string& value, const std::string& where) {
  h.byte_skip = parse_one_int(value, where);
  if (h.byte_skip < -1) throw Error(where + "must be -1 or more");
}

const std::map<std::string, FieldSetter>& field_setters() {
  static const std::map<std::string, FieldSetter> setters = {
      {"type", set_type},
      {"dimension", [](NrrdHeader& h, const std::string& v, const std::string& w) { h.dimension = parse_one_int(v, w); }},
      {"sizes", set_sizes},
      {"endian", set_endian},
      {"encoding", set_encoding},
      {"spacings", [](NrrdHeader& h, const std::string& v, const std::string& w) { h.spacings = glm::abs(parse_three_numbers(v, w)); }},
      {"space directions", [](NrrdHeader& h, const std::string& v, const std::string& w) { h.direction_lengths = parse_space_directions(v, w); }},
      {"data file", set_data_file},
      {"datafile", set_data_file},
      {"line skip", set_line_skip},
      {"lineskip", set_line_skip},
      {"byte skip", set_byte_skip},
      {"byteskip", set_byte_skip},
  };
  return setters;
}

// Everything else (space, space origin, kinds, content, units, min/max, ...) does not
// change how we render: the volume's box is centred on the origin whatever the file says.
void parse_field(NrrdHeader& h, const std::string& key, const std::string& value,
                 const std::string& where) {
  const auto& setters = field_setters();
  const auto it = setters.find(key);
  if (it != setters.end()) it->second(h, value, where);
}

void check_first_line(const std::string& path, std::string_view line) {
  if (line.size() != 8 || line.substr(0, 7) != "NRRD000" || line[7] < '1' || line[7] > '9')
    throw Error(path + ": not a NRRD file (the first line must be NRRD000x, got " + shown(line) + ")");
}

// Splits a "field: value" line; false for lines that carry no field ("key:=value" pairs
// are free-form metadata).
bool split_field_line(std::string_view line, const std::string& where, std::string& key,
                      std::string& value) {
  const size_t field_sep = line.find(": ");
  const size_t pair_sep = line.find(":=");
  if (pair_sep != line.npos && (field_sep == line.npos || pair_sep < field_sep)) return false;
  if (field_sep != line.npos) {
    key = line.substr(0, field_sep);
    value = trim(line.substr(field_sep + 2));
  } else if (line.back() == ':') {
    key = line.substr(0, line.size() - 1);
  } else {
    throw Error(where + "malformed header line " + shown(line) + " (expected 'field: value')");
  }
  key = lower(trim(key));
  return true;
}

}  // namespace

NrrdHeader read_nrrd_header(const std::string& path) {
  const uint64_t size = file_size_or_fail(path);
  const std::vector<uint8_t> head = read_bytes(path, 0, std::min<uint64_t>(size, kMaxHeaderBytes));
  const std::string_view text(reinterpret_cast<const char*>(head.data()), head.size());
  if (text.substr(0, 7) != "NRRD000") fail_file(path, "not a NRRD file (it must begin with NRRD000x)");
  NrrdHeader h;
  size_t pos = 0;
  for (int number = 1; pos < text.size(); ++number) {
    const size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos && head.size() < size) break;  // cut by kMaxHeaderBytes
    std::string_view line = text.substr(pos, nl == std::string_view::npos ? text.npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (number == 1) {
      check_first_line(path, line);
      continue;
    }
    if (line.empty()) {
      h.ended = true;
      h.data_offset = pos;
      break;
    }
    if (line[0] == '#') continue;
    const std::string where = path + ": header line " + std::to_string(number) + ": ";
    std::string key, value;
    if (split_field_line(line, where, key, value)) parse_field(h, key, value, where + key + ": ");
  }
  if (!h.ended && size > kMaxHeaderBytes && h.data_file.empty())
    fail_file(path, "no blank line ends the header within its first MiB");
  return h;
}

}  // namespace dtvr
