// Tests of load_volume (host/volume_io.cpp): .raw, attached .nrrd and detached .nhdr files
// written into a temporary folder, covering every voxel type, both byte orders, raw and gzip
// encodings, spacing from `spacings` and from diagonal `space directions`, the scene's
// overrides, and the errors a damaged or mismatched file must produce (never a crash).
#include <zlib.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "host/core/error.h"
#include "host/io/volume_io.h"
#include "tests/gzip_bytes.h"
#include "tests/temp_dir.h"

namespace fs = std::filesystem;
using namespace dtvr;
using Bytes = std::vector<uint8_t>;

namespace {

using dtvr::testing::TempDir;

void write_file(const std::string& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

Bytes operator+(const std::string& text, const Bytes& bytes) {
  Bytes out(text.begin(), text.end());
  out.insert(out.end(), bytes.begin(), bytes.end());
  return out;
}

// The bytes of `values` in the requested byte order (the tests run on little-endian x86).
template <typename T>
Bytes encode(const std::vector<T>& values, bool big_endian) {
  Bytes out(values.size() * sizeof(T));
  std::memcpy(out.data(), values.data(), out.size());
  if (big_endian)
    for (size_t i = 0; i < out.size(); i += sizeof(T)) std::reverse(out.begin() + i, out.begin() + i + sizeof(T));
  return out;
}

using dtvr::testing::gzip;

// A 3x2x4 volume whose voxel (i, j, k) holds base + i + 4 j + 16 k (times `scale`); every
// voxel differs, so a layout or byte-order slip changes the values checked.
constexpr int kNx = 3, kNy = 2, kNz = 4;
template <typename T>
std::vector<T> ramp(double base, double scale) {
  std::vector<T> v;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) v.push_back(T((base + i + 4 * j + 16 * k) * scale));
  return v;
}
double ramp_value(int i, int j, int k, double base, double scale) {
  return (base + i + 4 * j + 16 * k) * scale;
}

std::string header(const std::string& type, const std::string& encoding, const std::string& extra,
                   const std::string& endian = "little") {
  return "NRRD0004\n# written by volume_io_test\ntype: " + type + "\ndimension: 3\nsizes: 3 2 4\n" +
         "endian: " + endian + "\nencoding: " + encoding + "\n" + extra;
}

VolumeDesc file_desc(const std::string& path) {
  VolumeDesc d;
  d.file = path;
  return d;
}

}  // namespace

// Loading must fail with a dtvr::Error whose one-line message names the file and says what
// is wrong (`word`).
#define REQUIRE_LOAD_ERROR(desc, word)                                                   \
  do {                                                                                   \
    REQUIRE_THROWS_AS(load_volume(desc), dtvr::Error);                                   \
    REQUIRE_THROWS_WITH(load_volume(desc), Catch::Contains(word) &&                      \
                                               Catch::Contains((desc).file) &&           \
                                               !Catch::Contains("\n"));                  \
  } while (0)

TEST_CASE("raw uint8 volume: layout, default spacing and range", "[volume_io]") {
  TempDir tmp;
  const std::string path = tmp.file("ramp.raw");
  write_file(path, encode(ramp<uint8_t>(1, 1), false));
  VolumeDesc d = file_desc(path);
  d.dims = glm::ivec3(kNx, kNy, kNz);
  d.type = VoxelType::UInt8;
  const Volume v = load_volume(d);
  REQUIRE(v.dims == glm::ivec3(3, 2, 4));
  REQUIRE(v.type == VoxelType::UInt8);
  REQUIRE(v.spacing == glm::dvec3(1.0));
  CHECK(v.value(0, 0, 0) == 1);
  CHECK(v.value(2, 1, 3) == ramp_value(2, 1, 3, 1, 1));
  CHECK(v.value(1, 0, 2) == ramp_value(1, 0, 2, 1, 1));
  // SPEC §1: uint8 maps 0..255 whatever the data hold.
  CHECK(v.range_lo == 0.0);
  CHECK(v.range_hi == 255.0);

  d.spacing = glm::dvec3(0.5, 2, 3);
  d.range = glm::dvec2(10, 20);
  const Volume w = load_volume(d);
  CHECK(w.spacing == glm::dvec3(0.5, 2, 3));
  CHECK(w.range_lo == 10.0);
  CHECK(w.range_hi == 20.0);
}

TEST_CASE("raw multi-byte volumes in either byte order", "[volume_io]") {
  TempDir tmp;
  for (const bool big : {false, true}) {
    SECTION(big ? "big endian" : "little endian") {
      const std::string path = tmp.file("v.raw");
      VolumeDesc d = file_desc(path);
      d.dims = glm::ivec3(kNx, kNy, kNz);
      d.big_endian = big;

      write_file(path, encode(ramp<int16_t>(-200, 3), big));
      d.type = VoxelType::Int16;
      Volume v = load_volume(d);
      CHECK(v.value(0, 0, 0) == -600);
      CHECK(v.value(2, 1, 3) == ramp_value(2, 1, 3, -200, 3));
      // SPEC §1: other types map their min..max.
      CHECK(v.range_lo == -600);
      CHECK(v.range_hi == ramp_value(2, 1, 3, -200, 3));

      write_file(path, encode(ramp<uint16_t>(1000, 50), big));
      d.type = VoxelType::UInt16;
      v = load_volume(d);
      CHECK(v.value(1, 1, 2) == ramp_value(1, 1, 2, 1000, 50));
      CHECK(v.range_hi == ramp_value(2, 1, 3, 1000, 50));

      write_file(path, encode(ramp<float>(0.25, -0.5), big));
      d.type = VoxelType::Float32;
      v = load_volume(d);
      CHECK(v.value(2, 0, 1) == Approx(ramp_value(2, 0, 1, 0.25, -0.5)));
      CHECK(v.range_lo == Approx(ramp_value(2, 1, 3, 0.25, -0.5)));
      CHECK(v.range_hi == Approx(-0.125));
    }
  }
}

TEST_CASE("raw file errors: size mismatch and missing dims/type", "[volume_io]") {
  TempDir tmp;
  const std::string path = tmp.file("short.raw");
  Bytes data = encode(ramp<uint16_t>(0, 1), false);
  data.pop_back();
  write_file(path, data);
  VolumeDesc d = file_desc(path);
  d.dims = glm::ivec3(kNx, kNy, kNz);
  d.type = VoxelType::UInt16;
  // Both byte counts appear, so the user can tell which of dims and type is wrong.
  REQUIRE_LOAD_ERROR(d, "expected 48 bytes");
  REQUIRE_LOAD_ERROR(d, "found 47");
  data.push_back(0);
  data.push_back(0);
  write_file(path, data);
  REQUIRE_LOAD_ERROR(d, "found 49");

  d.dims.reset();
  REQUIRE_LOAD_ERROR(d, "volume.dims");
  d.dims = glm::ivec3(kNx, kNy, kNz);
  d.type.reset();
  REQUIRE_LOAD_ERROR(d, "volume.type");
  d.type = VoxelType::UInt8;
  d.dims = glm::ivec3(0, 2, 2);
  REQUIRE_LOAD_ERROR(d, "at least 1");
  d.dims = glm::ivec3(1 << 20, 1 << 20, 1 << 20);  // 2^60 voxels: refused before allocating
  REQUIRE_LOAD_ERROR(d, "2^34");
}

TEST_CASE("attached NRRD, raw encoding, spacings with negative entries", "[volume_io]") {
  TempDir tmp;
  const std::string path = tmp.file("v.nrrd");
  write_file(path, header("ushort", "raw", "spacings: 0.5 -2 1.25\nspace origin: (1,2,3)\nkinds: domain domain domain\n\n") +
                       encode(ramp<uint16_t>(7, 2), false));
  const Volume v = load_volume(file_desc(path));
  REQUIRE(v.dims == glm::ivec3(3, 2, 4));
  REQUIRE(v.type == VoxelType::UInt16);
  CHECK(v.spacing == glm::dvec3(0.5, 2, 1.25));
  CHECK(v.value(2, 1, 3) == ramp_value(2, 1, 3, 7, 2));
  CHECK(v.value(0, 1, 1) == ramp_value(0, 1, 1, 7, 2));
  CHECK(v.range_lo == 14);
  CHECK(v.range_hi == ramp_value(2, 1, 3, 7, 2));
}

TEST_CASE("attached NRRD, gzip, big-endian float, diagonal space directions", "[volume_io]") {
  TempDir tmp;
  const std::string path = tmp.file("v.nrrd");
  write_file(path, header("float", "gzip",
                          "space: left-posterior-superior\n"
                          "space directions: (-0.75,0,0) (0,1.5,0) (0, 0, -3)\n"
                          "key:=value: with a colon\n\n",
                          "big") +
                       gzip(encode(ramp<float>(-1, 0.5), true)));
  VolumeDesc d = file_desc(path);
  const Volume v = load_volume(d);
  REQUIRE(v.type == VoxelType::Float32);
  CHECK(v.spacing == glm::dvec3(0.75, 1.5, 3));
  CHECK(v.value(1, 1, 2) == Approx(ramp_value(1, 1, 2, -1, 0.5)));
  CHECK(v.range_lo == Approx(-0.5));

  // The scene may restate dims and type if they agree, and overrides spacing and range.
  d.dims = glm::ivec3(3, 2, 4);
  d.type = VoxelType::Float32;
  d.spacing = glm::dvec3(1, 1, 1);
  d.range = glm::dvec2(0, 1);
  const Volume w = load_volume(d);
  CHECK(w.spacing == glm::dvec3(1.0));
  CHECK(w.range_hi == 1.0);
}

TEST_CASE("NRRD type spellings and int16 gzip", "[volume_io]") {
  TempDir tmp;
  const std::string path = tmp.file("t.nrrd");
  const std::pair<const char*, VoxelType> spellings[] = {
      {"uchar", VoxelType::UInt8},          {"unsigned char", VoxelType::UInt8},
      {"uint8", VoxelType::UInt8},          {"uint8_t", VoxelType::UInt8},
      {"short", VoxelType::Int16},          {"short int", VoxelType::Int16},
      {"signed short", VoxelType::Int16},   {"signed short int", VoxelType::Int16},
      {"int16", VoxelType::Int16},          {"int16_t", VoxelType::Int16},
      {"ushort", VoxelType::UInt16},        {"unsigned short", VoxelType::UInt16},
      {"unsigned short int", VoxelType::UInt16}, {"uint16", VoxelType::UInt16},
      {"uint16_t", VoxelType::UInt16},      {"float", VoxelType::Float32},
  };
  for (const auto& [name, type] : spellings) {
    CAPTURE(name);
    Bytes data;
    switch (type) {
      case VoxelType::UInt8: data = encode(ramp<uint8_t>(5, 1), false); break;
      case VoxelType::Int16: data = encode(ramp<int16_t>(-50, 1), false); break;
      case VoxelType::UInt16: data = encode(ramp<uint16_t>(5, 1), false); break;
      case VoxelType::Float32: data = encode(ramp<float>(5, 1), false); break;
    }
    write_file(path, header(name, "gz", "\n") + gzip(data));
    const Volume v = load_volume(file_desc(path));
    CHECK(v.type == type);
    CHECK(v.value(2, 1, 3) == ramp_value(2, 1, 3, type == VoxelType::Int16 ? -50 : 5, 1));
  }
}

TEST_CASE("detached .nhdr headers, data file relative to the header", "[volume_io]") {
  TempDir tmp;
  fs::create_directories(tmp.file("hdr"));
  const Bytes voxels = encode(ramp<int16_t>(-300, 1), true);

  SECTION("data file, gzip") {
    write_file(tmp.file("hdr/v.raw.gz"), gzip(voxels));
    write_file(tmp.file("hdr/v.nhdr"), header("int16", "gzip", "data file: v.raw.gz\n", "big") + Bytes{});
    const Volume v = load_volume(file_desc(tmp.file("hdr/v.nhdr")));
    CHECK(v.value(2, 1, 3) == ramp_value(2, 1, 3, -300, 1));
    CHECK(v.range_lo == -300);
  }
  SECTION("datafile in a parent folder, raw, line skip and byte skip") {
    write_file(tmp.file("v.dat"), std::string("two lines\nof preamble\nXY") + voxels);
    write_file(tmp.file("hdr/v.nhdr"),
               header("int16", "raw", "datafile: ../v.dat\nline skip: 2\nbyte skip: 2\n", "big") + Bytes{});
    const Volume v = load_volume(file_desc(tmp.file("hdr/v.nhdr")));
    CHECK(v.value(0, 0, 0) == -300);
    CHECK(v.value(1, 1, 2) == ramp_value(1, 1, 2, -300, 1));
  }
  SECTION("byte skip -1: the data are the file's last bytes") {
    write_file(tmp.file("hdr/v.dat"), std::string("arbitrary leading junk") + voxels);
    write_file(tmp.file("hdr/v.nhdr"), header("int16", "raw", "data file: v.dat\nbyte skip: -1\n", "big") + Bytes{});
    CHECK(load_volume(file_desc(tmp.file("hdr/v.nhdr"))).value(2, 1, 3) == ramp_value(2, 1, 3, -300, 1));
  }
  SECTION("missing data file is an error naming it") {
    write_file(tmp.file("hdr/v.nhdr"), header("int16", "raw", "data file: gone.raw\n", "big") + Bytes{});
    REQUIRE_THROWS_WITH(load_volume(file_desc(tmp.file("hdr/v.nhdr"))),
                        Catch::Contains("gone.raw") && Catch::Contains("no such file"));
  }
  SECTION("a detached header must name its data") {
    const VolumeDesc d = file_desc(tmp.file("hdr/v.nhdr"));
    write_file(d.file, header("int16", "raw", "\n", "big") + Bytes{});
    REQUIRE_LOAD_ERROR(d, "data file");
  }
}

TEST_CASE("NRRD errors name the file and what is wrong", "[volume_io]") {
  TempDir tmp;
  const VolumeDesc d = file_desc(tmp.file("bad.nrrd"));
  const Bytes u8 = encode(ramp<uint8_t>(0, 1), false);
  const auto write = [&](const std::string& head, const Bytes& data) { write_file(d.file, head + data); };

  SECTION("missing file") { REQUIRE_LOAD_ERROR(d, "no such file"); }
  SECTION("not a NRRD") {
    write("P6\n3 2\n255\n\n", u8);
    REQUIRE_LOAD_ERROR(d, "NRRD000");
  }
  SECTION("truncated raw data") {
    write(header("uchar", "raw", "\n"), Bytes(u8.begin(), u8.end() - 1));
    REQUIRE_LOAD_ERROR(d, "truncated");
  }
  SECTION("truncated gzip data") {
    const Bytes z = gzip(u8);
    write(header("uchar", "gzip", "\n"), Bytes(z.begin(), z.end() - 12));
    REQUIRE_LOAD_ERROR(d, "expected 24 bytes");
  }
  SECTION("gzip data holding more voxels than the sizes") {
    Bytes more = u8;
    more.push_back(1);
    write(header("uchar", "gzip", "\n"), gzip(more));
    REQUIRE_LOAD_ERROR(d, "more than");
  }
  SECTION("corrupt gzip data") {
    Bytes z = gzip(u8);
    for (size_t i = 10; i < z.size(); ++i) z[i] ^= 0x5a;
    write(header("uchar", "gzip", "\n"), z);
    REQUIRE_LOAD_ERROR(d, "gzip");
  }
  SECTION("scene dims disagree") {
    write(header("uchar", "raw", "\n"), u8);
    VolumeDesc s = d;
    s.dims = glm::ivec3(1, 2, 3);
    REQUIRE_LOAD_ERROR(s, "volume.dims: [1,2,3] disagrees with the file's [3,2,4]");
  }
  SECTION("scene type disagrees") {
    write(header("uchar", "raw", "\n"), u8);
    VolumeDesc s = d;
    s.type = VoxelType::UInt16;
    REQUIRE_LOAD_ERROR(s, "volume.type");
  }
  SECTION("non-diagonal space directions") {
    write(header("uchar", "raw", "space directions: (0,1,0) (1,0,0) (0,0,1)\n\n"), u8);
    REQUIRE_LOAD_ERROR(d, "diagonal");
  }
  SECTION("'none' space direction") {
    write(header("uchar", "raw", "space directions: none (1,0,0) (0,0,1)\n\n"), u8);
    REQUIRE_LOAD_ERROR(d, "none");
  }
  SECTION("unknown type") {
    write(header("int", "raw", "\n"), u8);
    REQUIRE_LOAD_ERROR(d, "unsupported NRRD type");
    write(header("double", "raw", "\n"), u8);
    REQUIRE_LOAD_ERROR(d, "type");
  }
  SECTION("bad encoding") {
    write(header("uchar", "bzip2", "\n"), u8);
    REQUIRE_LOAD_ERROR(d, "encoding");
    write(header("uchar", "ascii", "\n"), u8);
    REQUIRE_LOAD_ERROR(d, "encoding");
  }
  SECTION("dimension 2") {
    write("NRRD0004\ntype: uchar\ndimension: 2\nsizes: 6 4\nencoding: raw\n\n", u8);
    REQUIRE_LOAD_ERROR(d, "dimension");
  }
  SECTION("sizes that do not match the dimension") {
    write("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 6 4\nencoding: raw\n\n", u8);
    REQUIRE_LOAD_ERROR(d, "sizes");
    write("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 6 4 x\nencoding: raw\n\n", u8);
    REQUIRE_LOAD_ERROR(d, "sizes");
  }
  SECTION("huge sizes are refused before allocating") {
    write("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2000000000 2000000000 2000000000\nencoding: raw\n\n", u8);
    REQUIRE_LOAD_ERROR(d, "2^34");
    write("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 99999999999 1 1\nencoding: raw\n\n", u8);
    REQUIRE_LOAD_ERROR(d, "sizes");
  }
  SECTION("malformed header line") {
    write(header("uchar", "raw", "this is not a field\n\n"), u8);
    REQUIRE_LOAD_ERROR(d, "malformed");
  }
  SECTION("missing required fields") {
    write("NRRD0004\ndimension: 3\nsizes: 3 2 4\nencoding: raw\n\n", u8);
    REQUIRE_LOAD_ERROR(d, "type");
    write("NRRD0004\ntype: short\ndimension: 3\nsizes: 3 2 4\nencoding: raw\n\n", u8);
    REQUIRE_LOAD_ERROR(d, "endian");
  }
  SECTION("zero spacing") {
    write(header("uchar", "raw", "spacings: 1 0 1\n\n"), u8);
    REQUIRE_LOAD_ERROR(d, "spacing");
    VolumeDesc s = d;  // the scene's spacing takes over, so the file's does not matter
    s.spacing = glm::dvec3(1, 1, 1);
    CHECK(load_volume(s).spacing == glm::dvec3(1.0));
  }
  SECTION("unknown extension") {
    const VolumeDesc other = file_desc(tmp.file("v.vtk"));
    write_file(other.file, u8);
    REQUIRE_LOAD_ERROR(other, "format");
  }
}

TEST_CASE("damaged NRRD files fail with dtvr::Error, never a crash", "[volume_io]") {
  TempDir tmp;
  const std::string path = tmp.file("cut.nrrd");
  const Bytes whole = header("ushort", "gzip", "spacings: 1 2 3\n\n") + gzip(encode(ramp<uint16_t>(0, 1), false));
  // Every prefix of a valid file: all but the complete one must be rejected cleanly.
  for (size_t n = 0; n < whole.size(); ++n) {
    CAPTURE(n);
    write_file(path, Bytes(whole.begin(), whole.begin() + std::ptrdiff_t(n)));
    REQUIRE_THROWS_AS(load_volume(file_desc(path)), Error);
  }
  write_file(path, whole);
  REQUIRE_NOTHROW(load_volume(file_desc(path)));
  const Volume intact = load_volume(file_desc(path));
  // Single flipped bytes: a dtvr::Error of one line naming the file, or (a byte that
  // says nothing about the voxels: the comment line, a field name turned unknown, the gzip
  // header's MTIME, XFL and OS at offsets 4-9) the intact voxels; never other voxels.
  // gzip's CRC-32 and length catch every flip in the deflate stream and its trailer.
  const size_t gzip_start = whole.size() - gzip(encode(ramp<uint16_t>(0, 1), false)).size();
  int loaded = 0;
  for (size_t n = 0; n < whole.size(); ++n) {
    CAPTURE(n);
    Bytes damaged = whole;
    damaged[n] ^= 0xff;
    write_file(path, damaged);
    try {
      const Volume v = load_volume(file_desc(path));
      CHECK(v.dims == intact.dims);
      CHECK(v.bytes == intact.bytes);
      CHECK((n < gzip_start || (n >= gzip_start + 4 && n <= gzip_start + 9)));
      ++loaded;
    } catch (const Error& e) {
      CHECK_THAT(e.what(), Catch::Contains(path) && !Catch::Contains("\n"));
    }
  }
  // Measured: 40 of the 156 load (26 comment bytes, 8 of "spacings: ", 6 gzip header bytes).
  CHECK(loaded <= 40);
}

// Found by fuzz_volume (docs/reliability.md): 2^21 * 2^21 * 2^22 voxels wrap a 64-bit
// product to 0, which passed the 2^34 limit and "matched" an empty data section, so a
// volume claiming 2^64 voxels loaded with no bytes at all.
TEST_CASE("dims whose voxel count overflows 64 bits are refused", "[volume_io][fuzz]") {
  TempDir tmp;
  const std::string nrrd = tmp.file("wrap.nrrd");
  write_file(nrrd, std::string("NRRD0004\ntype: float\ndimension: 3\nsizes: 2097152 2097152 4194304\n"
                           "endian: little\nencoding: raw\n\n") + Bytes());
  REQUIRE_LOAD_ERROR(file_desc(nrrd), "2^34");
  VolumeDesc raw = file_desc(tmp.file("wrap.raw"));
  write_file(raw.file, Bytes());
  raw.dims = glm::ivec3(1 << 21, 1 << 21, 1 << 22);
  raw.type = VoxelType::Float32;
  REQUIRE_LOAD_ERROR(raw, "2^34");
  VolumeDesc procedural;
  procedural.procedural = "sphere";
  procedural.dims = glm::ivec3(1 << 21, 1 << 21, 1 << 22);
  REQUIRE_THROWS_WITH(load_volume(procedural), Catch::Contains("exceed 2^30 voxels"));
}

// Found by fuzz_volume: a gzip NRRD whose sizes promise 32 GB made the reader allocate
// (and zero) the 32 GB before inflating its 23 bytes. Deflate expands at most 1032:1, so
// such a promise is refused from the compressed size before anything is allocated.
TEST_CASE("gzip data too small for the promised size are refused before allocating", "[volume_io][fuzz]") {
  TempDir tmp;
  const std::string path = tmp.file("bomb.nrrd");
  write_file(path, std::string("NRRD0004\ntype: float\ndimension: 3\nsizes: 2000 2000 2000\nendian: little\n"
                               "encoding: gzip\n\n") + gzip(Bytes{1, 2, 3}));
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE_LOAD_ERROR(file_desc(path), "cannot hold");
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(1));  // nothing was zeroed
}

TEST_CASE("procedural volumes through load_volume", "[volume_io]") {
  VolumeDesc d;
  d.procedural = "sphere";
  REQUIRE_THROWS_WITH(load_volume(d), Catch::Contains("volume.dims"));
  d.dims = glm::ivec3(8, 8, 8);
  d.spacing = glm::dvec3(2, 2, 2);
  const Volume v = load_volume(d);
  CHECK(v.dims == glm::ivec3(8));
  CHECK(v.spacing == glm::dvec3(2.0));
  CHECK(v.range_hi == 255.0);
  d.spacing = glm::dvec3(1, -1, 1);
  REQUIRE_THROWS_WITH(load_volume(d), Catch::Contains("volume.spacing"));
}

// Only where the data set is there at configure time (tests/CMakeLists.txt): a clean
// checkout (CI) has no ../shared/data, and a test that passed there without reading
// anything would claim a check that never ran. Where it is compiled, it must read.
#ifdef DTVR_SHARED_DATA_DIR
TEST_CASE("shared data: headsq.nrrd", "[volume_io][data]") {
  const std::string path = std::string(DTVR_SHARED_DATA_DIR) + "/headsq.nrrd";
  REQUIRE(fs::exists(path));
  const Volume v = load_volume(file_desc(path));
  CHECK(v.dims == glm::ivec3(64, 64, 93));
  CHECK(v.type == VoxelType::UInt16);
  CHECK(v.spacing.x == Approx(3.2));
  CHECK(v.spacing.y == Approx(3.2));
  CHECK(v.spacing.z == Approx(1.5));
  CHECK(v.bytes.size() == size_t(64) * 64 * 93 * 2);
  CHECK(v.range_lo >= 0.0);
  CHECK(v.range_hi > 1000.0);  // a CT head: bone well above soft tissue
}
#endif
