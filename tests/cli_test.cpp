// End-to-end tests of the dtvr command line (SPEC §5): the real binary runs as a child
// process in a fresh temporary folder; its exit status, stdout and stderr are captured
// separately. Covers the default render (PNG and EXR), --stats, `dtvr devices`, every
// bad-input case (one "dtvr: error: " line on stderr, non-zero exit, no file left behind),
// a missing OpenCL platform, a failing kernel build, and renders of .raw and gzip .nrrd
// volumes and of the CPU reference method.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "host/core/image.h"
#include "host/io/image_io.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// --- Running the binary ---

struct RunResult {
  int exit_code = -1;    // the exit status, or -signal if the child was killed (a crash)
  std::string out, err;  // stdout and stderr, captured separately
};

std::string read_file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

fs::path unique_temp_path(const std::string& prefix) {
  static std::atomic<int> counter{0};
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  return fs::temp_directory_path() / (prefix + std::to_string(::getpid()) + "_" +
                                      std::to_string(stamp) + "_" + std::to_string(counter++));
}

// A fresh folder, removed with everything in it at the end of the scope.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix = "dtvr_cli_") : dir_(unique_temp_path(prefix)) {
    fs::create_directories(dir_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return dir_; }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

// Runs argv_strings[0] with the rest as its arguments in folder `cwd`. `env_prefix`
// holds space-separated NAME=VALUE assignments added to the child's environment. stdout and stderr go to files
// in a capture folder outside `cwd`, so they never show up as "left-over output".
RunResult run_program(std::vector<std::string> argv_strings, const std::string& cwd,
                      const std::string& env_prefix) {
  ScratchDir capture("dtvr_cli_capture_");
  const std::string out_path = capture.file("stdout"), err_path = capture.file("stderr");
  std::vector<std::string> env;
  {
    std::istringstream ss(env_prefix);
    std::string assignment;
    while (ss >> assignment) env.push_back(assignment);
  }
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(&s[0]);
  argv.push_back(nullptr);

  RunResult r;
  const pid_t pid = ::fork();
  if (pid < 0) {
    r.err = "fork failed";
    return r;
  }
  if (pid == 0) {  // child: only async-signal-safe-ish calls, then exec
    const int out_fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (out_fd < 0 || err_fd < 0 || null_fd < 0 || ::chdir(cwd.c_str()) != 0) ::_exit(126);
    ::dup2(null_fd, 0);
    ::dup2(out_fd, 1);
    ::dup2(err_fd, 2);
    for (std::string& e : env) ::putenv(&e[0]);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status))
    r.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status))
    r.exit_code = -WTERMSIG(status);
  r.out = read_file_text(out_path);
  r.err = read_file_text(err_path);
  return r;
}

RunResult run_dtvr(const std::vector<std::string>& args, const std::string& cwd,
                   const std::string& env_prefix = "") {
  std::vector<std::string> argv = {DTVR_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_program(argv, cwd, env_prefix);
}

// --- Checks ---

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) lines.push_back(line);
  return lines;
}

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    names.insert(fs::relative(e.path(), dir).string());
  return names;
}

std::string describe(const RunResult& r) {
  return "exit code " + std::to_string(r.exit_code) + "\n--- stdout ---\n" + r.out +
         "--- stderr ---\n" + r.err + "--------------";
}

// A clean failure: exited (no crash) with a non-zero code, nothing on stdout, stderr is
// exactly one line "dtvr: error: ..." that contains every keyword, and `dir` holds exactly
// what it held before the run (no output image, stats file or *.tmp-* file).
void check_clean_failure(const RunResult& r, const fs::path& dir,
                         const std::set<std::string>& before,
                         const std::vector<std::string>& keywords) {
  INFO(describe(r));
  CHECK(r.exit_code > 0);  // negative: killed by a signal
  CHECK(r.out.empty());    // no result printed for a run that failed
  const auto lines = lines_of(r.err);
  CHECK(lines.size() == 1);
  REQUIRE(!lines.empty());
  CHECK(lines.front().rfind("dtvr: error: ", 0) == 0);
  CHECK(r.err.back() == '\n');
  for (const std::string& k : keywords) {
    INFO("keyword: " << k);
    CHECK(lines.front().find(k) != std::string::npos);
  }
  const auto after = listing(dir);
  std::vector<std::string> added;
  for (const auto& n : after)
    if (!before.count(n)) added.push_back(n);
  INFO("files left behind: " << [&] {
    std::string s;
    for (const auto& n : added) s += n + " ";
    return s;
  }());
  CHECK(added.empty());
}

// Bytes of a file, or empty if it cannot be read.
std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool is_png(const std::string& path) {
  static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const auto b = read_bytes(path);
  return b.size() >= 8 && std::memcmp(b.data(), sig, 8) == 0;
}

bool is_exr(const std::string& path) {
  const auto b = read_bytes(path);
  return b.size() >= 4 && b[0] == 0x76 && b[1] == 0x2f && b[2] == 0x31 && b[3] == 0x01;
}

// --- Input files ---

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// An n^3 uint8 ball: 200 inside radius 0.35 n of the centre, 0 outside.
std::vector<uint8_t> sphere_voxels(int n) {
  std::vector<uint8_t> v(size_t(n) * n * n);
  const double c = 0.5 * (n - 1), r = 0.35 * n;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double d = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
        v[(size_t(z) * n + y) * n + x] = d < r ? 200 : 0;
      }
  return v;
}

void write_raw(const std::string& path, const std::vector<uint8_t>& voxels) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(voxels.data()), std::streamsize(voxels.size()));
}

// An attached NRRD: text header, then the voxels gzip-compressed with zlib's gz* API.
void write_gzip_nrrd(const std::string& path, int n, const std::vector<uint8_t>& voxels) {
  write_text(path, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: " + std::to_string(n) + " " +
                       std::to_string(n) + " " + std::to_string(n) +
                       "\nspacings: 1 1 1\nencoding: gzip\n\n");
  gzFile gz = gzopen(path.c_str(), "ab");
  REQUIRE(gz != nullptr);
  REQUIRE(gzwrite(gz, voxels.data(), unsigned(voxels.size())) == int(voxels.size()));
  REQUIRE(gzclose(gz) == Z_OK);
}

// A small valid scene around the volume description `volume`, looking at a 16^3 box.
json small_scene(const json& volume) {
  return json{
      {"volume", volume},
      {"transfer_function",
       {{"points", {{0.0, 0, 0, 0, 0}, {0.5, 1, 0.8, 0.6, 0.3}, {1.0, 1, 1, 1, 0.6}}}}},
      {"camera",
       {{"projection", "perspective"},
        {"eye", {0, -60, 0}},
        {"target", {0, 0, 0}},
        {"up", {0, 0, 1}},
        {"fov_y_deg", 30}}},
      {"light", {{"direction", {0.3, -0.5, 0.8}}, {"ambient", 0.1}}},
      {"image", {{"width", 32}, {"height", 32}, {"background", {0, 0, 0, 1}}}},
      {"quality", {{"slice_spacing", 1.0}, {"light_resolution", 64}}}};
}

json procedural_scene() { return small_scene({{"procedural", "head_phantom"}, {"dims", {16, 16, 16}}}); }

const std::vector<std::string> kFast = {"--size", "96x96", "--slice-spacing", "2",
                                        "--light-resolution", "64"};

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// mpirun as root, with more ranks than cores, one PoCL thread a rank (as tests/mpi).
const std::string kMpiEnv = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                            "OMPI_MCA_rmaps_base_oversubscribe=1 POCL_MAX_PTHREAD_COUNT=1";

// An empty vendors folder: the ocl-icd loader then finds no platform at all.
std::string no_platform_env(const fs::path& empty_dir) {
  return "OCL_ICD_VENDORS=" + empty_dir.string() + " OPENCL_VENDOR_PATH=" + empty_dir.string();
}

}  // namespace

// --- 1. Default render ---

TEST_CASE("dtvr render with no arguments writes dtvr.png", "[cli]") {
  ScratchDir dir;
  const RunResult r = run_dtvr({"render"}, dir.path().string());
  INFO(describe(r));
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  const std::string png = dir.file("dtvr.png");
  REQUIRE(fs::exists(png));
  CHECK(is_png(png));
  CHECK(fs::file_size(png) > 10 * 1024);
  CHECK(listing(dir.path()) == std::set<std::string>{"dtvr.png"});  // no temporaries left
}

TEST_CASE("dtvr render --out x.exr writes an OpenEXR file", "[cli]") {
  ScratchDir dir;
  const RunResult r = run_dtvr(
      {"render", "--out", "x.exr", "--size", "64x64", "--slice-spacing", "2", "--light-resolution", "64"},
      dir.path().string());
  INFO(describe(r));
  REQUIRE(r.exit_code == 0);
  REQUIRE(is_exr(dir.file("x.exr")));
  const dtvr::Image im = dtvr::read_exr(dir.file("x.exr"));
  CHECK(im.width == 64);
  CHECK(im.height == 64);
  CHECK(listing(dir.path()) == std::set<std::string>{"x.exr"});
}

// --- 2. Statistics ---

TEST_CASE("dtvr render --stats writes the statistics as JSON", "[cli]") {
  ScratchDir dir;
  const RunResult r = run_dtvr(concat({"render", "--stats", "s.json"}, kFast), dir.path().string());
  INFO(describe(r));
  REQUIRE(r.exit_code == 0);
  CHECK(is_png(dir.file("dtvr.png")));
  json s;
  REQUIRE_NOTHROW(s = json::parse(read_file_text(dir.file("s.json"))));
  INFO(s.dump(2));
  REQUIRE(s.is_object());
  CHECK(s.contains("device"));
  CHECK(s.contains("wall_ms"));
  REQUIRE(s.contains("slices"));
  CHECK(s["slices"].is_number());
  CHECK(s["slices"].get<double>() > 0);
  REQUIRE(s.contains("samples"));
  CHECK(s["samples"].is_number());
  CHECK(s["samples"].get<double>() > 0);
  REQUIRE(s.contains("render_pass"));
  REQUIRE(s["render_pass"].contains("device_ms_eye"));
  CHECK(s["render_pass"]["device_ms_eye"].get<double>() > 0);
  CHECK(listing(dir.path()) == std::set<std::string>{"dtvr.png", "s.json"});
}

// --- 3. Devices ---

TEST_CASE("dtvr devices lists the OpenCL devices", "[cli]") {
  ScratchDir dir;
  const RunResult r = run_dtvr({"devices"}, dir.path().string());
  INFO(describe(r));
  REQUIRE(r.exit_code == 0);
  bool found = false;
  for (const std::string& line : lines_of(r.out))
    if (line.find("compute units") != std::string::npos) found = true;
  CHECK(found);
  CHECK(r.err.empty());
}

// A scene with translucency renders through the command line with both methods, and the
// light differs from the same scene's shadows only.
TEST_CASE("dtvr render with light.scattering, slicing and lightvolume", "[cli][scattering]") {
  ScratchDir dir;
  json scene = procedural_scene();
  write_text(dir.file("plain.json"), scene.dump(2));
  scene["light"]["scattering"] = {{"albedo", 0.9}, {"indirect_attenuation", {0.2, 0.5, 0.8}}};
  write_text(dir.file("translucent.json"), scene.dump(2));
  const std::string cwd = dir.path().string();
  for (const char* method : {"slicing", "lightvolume"}) {
    INFO(method);
    const RunResult plain = run_dtvr(concat({"render", "--scene", "plain.json", "--out", "p.exr", "--method", method}, kFast), cwd);
    const RunResult lit = run_dtvr(concat({"render", "--scene", "translucent.json", "--out", "t.exr", "--method", method}, kFast), cwd);
    INFO(describe(plain) << describe(lit));
    REQUIRE(plain.exit_code == 0);
    REQUIRE(lit.exit_code == 0);
    const dtvr::Image a = dtvr::read_exr(dir.file("p.exr")), b = dtvr::read_exr(dir.file("t.exr"));
    double brighter = 0;  // scattered light only adds light
    for (size_t i = 0; i < a.rgba.size(); ++i) brighter += double(b.rgba[i]) - double(a.rgba[i]);
    CHECK(brighter > 0.0);
  }
}

// --- 4. Bad input ---

namespace {

struct BadInput {
  const char* name;
  // Writes the case's input files into the folder and returns any arguments they need
  // (typically "--scene", "scene.json").
  std::function<std::vector<std::string>(const ScratchDir&)> setup;
  std::vector<std::string> args;      // appended after "render" and the setup's arguments
  std::vector<std::string> keywords;  // each must appear in the error line
  std::string env;                    // NAME=VALUE assignments for the child
};

// Setup that writes `scene` as scene.json.
std::function<std::vector<std::string>(const ScratchDir&)> scene_file(const json& scene) {
  return [scene](const ScratchDir& d) {
    write_text(d.file("scene.json"), scene.dump(2));
    return std::vector<std::string>{"--scene", "scene.json"};
  };
}

json with(json scene, const json::json_pointer& ptr, const json& value) {
  scene[ptr] = value;
  return scene;
}

// A 4x4x4 uint8 gzip NRRD whose compressed data end half-way.
std::vector<std::string> truncated_nrrd(const ScratchDir& d) {
  const std::string full = d.file("full.gz.tmp");
  {
    gzFile gz = gzopen(full.c_str(), "wb");
    std::vector<uint8_t> voxels(64);
    for (size_t i = 0; i < voxels.size(); ++i) voxels[i] = uint8_t(i * 37);
    gzwrite(gz, voxels.data(), unsigned(voxels.size()));
    gzclose(gz);
  }
  std::vector<uint8_t> gz = read_bytes(full);
  fs::remove(full);
  gz.resize(gz.size() / 2);
  const std::string path = d.file("trunc.nrrd");
  write_text(path, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: gzip\n\n");
  std::ofstream(path, std::ios::binary | std::ios::app)
      .write(reinterpret_cast<const char*>(gz.data()), std::streamsize(gz.size()));
  write_text(d.file("scene.json"), small_scene({{"file", "trunc.nrrd"}}).dump(2));
  return std::vector<std::string>{"--scene", "scene.json"};
}

// The same header followed by bytes that are not gzip at all.
std::vector<std::string> garbage_nrrd(const ScratchDir& d) {
  write_text(d.file("garbage.nrrd"),
             "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: gzip\n\nthis is not gzip");
  write_text(d.file("scene.json"), small_scene({{"file", "garbage.nrrd"}}).dump(2));
  return std::vector<std::string>{"--scene", "scene.json"};
}

// A 2x2x2 uint8 NIfTI-1 file whose dim[0] says 9 axes: libnifti refuses it, and prints
// its own "** ERROR" lines on stderr unless dtvr checks first (issue #14, fuzz_volume).
std::vector<std::string> bad_nifti(const ScratchDir& d) {
  std::vector<uint8_t> file(352 + 8, 0);
  const auto put16 = [&](size_t at, int16_t v) { std::memcpy(&file[at], &v, 2); };
  const int32_t header_size = 348;
  std::memcpy(&file[0], &header_size, 4);
  const int16_t dims[8] = {9, 2, 2, 2, 1, 1, 1, 1};
  for (int i = 0; i < 8; ++i) put16(40 + size_t(i) * 2, dims[i]);
  put16(70, 2);  // DT_UNSIGNED_CHAR
  put16(72, 8);
  const float pixdim[4] = {1, 1, 1, 1}, vox_offset = 352;
  std::memcpy(&file[76], pixdim, sizeof pixdim);
  std::memcpy(&file[108], &vox_offset, 4);
  std::memcpy(&file[344], "n+1", 4);
  std::ofstream(d.file("bad.nii"), std::ios::binary)
      .write(reinterpret_cast<const char*>(file.data()), std::streamsize(file.size()));
  write_text(d.file("scene.json"), small_scene({{"file", "bad.nii"}}).dump(2));
  return std::vector<std::string>{"--scene", "scene.json"};
}

std::vector<BadInput> bad_inputs() {
  const json base = procedural_scene();
  using P = json::json_pointer;
  const std::vector<uint8_t> ball = sphere_voxels(16);
  std::vector<BadInput> cases = {
      {"missing scene file",
       [](const ScratchDir&) { return std::vector<std::string>{"--scene", "nope.json"}; }, {},
       {"nope.json"}},
      {"malformed JSON",
       [](const ScratchDir& d) {
         write_text(d.file("scene.json"), "{ \"volume\": { \"procedural\": ");
         return std::vector<std::string>{"--scene", "scene.json"};
       },
       {}, {"scene.json", "JSON"}},
      {"unknown key", scene_file(with(base, P("/camera/zoom"), 2)), {}, {"camera.zoom"}},
      {"unknown top-level key", scene_file(with(base, P("/lights"), json::object())), {}, {"lights"}},
      {"wrong type", scene_file(with(base, P("/camera/fov_y_deg"), "wide")), {}, {"camera.fov_y_deg"}},
      {"wrong type of a bool", scene_file(with(base, P("/quality/early_termination"), 1)), {},
       {"quality.early_termination"}},
      {"out-of-range fov", scene_file(with(base, P("/camera/fov_y_deg"), 200)), {},
       {"camera.fov_y_deg"}},
      {"zero light direction", scene_file(with(base, P("/light/direction"), {0, 0, 0})), {},
       {"light.direction"}},
      {"up parallel to the view", scene_file(with(base, P("/camera/up"), {0, -2, 0})), {},
       {"camera.up"}},
      {"raw volume without dims",
       [ball](const ScratchDir& d) {
         write_raw(d.file("ball.raw"), ball);
         write_text(d.file("scene.json"), small_scene({{"file", "ball.raw"}, {"type", "uint8"}}).dump());
         return std::vector<std::string>{"--scene", "scene.json"};
       },
       {}, {"volume.dims"}},
      {"raw file size disagrees with dims",
       [ball](const ScratchDir& d) {
         write_raw(d.file("bad.raw"), ball);  // 16^3 bytes, the scene says 16x16x17 uint16
         write_text(d.file("scene.json"),
                    small_scene({{"file", "bad.raw"}, {"dims", {16, 16, 17}}, {"type", "uint16"}}).dump());
         return std::vector<std::string>{"--scene", "scene.json"};
       },
       {}, {"bad.raw"}},
      {"truncated gzip NRRD", truncated_nrrd, {}, {"trunc.nrrd"}},
      {"gzip NRRD with garbage data", garbage_nrrd, {}, {"garbage.nrrd"}},
      {"NIfTI header with 9 axes", bad_nifti, {}, {"bad.nii", "dim[0] 9"}},
      {"NRRD dims disagree with the scene",
       [ball](const ScratchDir& d) {
         write_gzip_nrrd(d.file("ball.nrrd"), 16, ball);
         write_text(d.file("scene.json"),
                    small_scene({{"file", "ball.nrrd"}, {"dims", {8, 8, 8}}}).dump());
         return std::vector<std::string>{"--scene", "scene.json"};
       },
       {}, {"volume.dims"}},
      {"missing volume file",
       [](const ScratchDir& d) {
         write_text(d.file("scene.json"), small_scene({{"file", "absent.nrrd"}}).dump());
         return std::vector<std::string>{"--scene", "scene.json"};
       },
       {}, {"absent.nrrd"}},
      {"unsupported output extension", scene_file(base), {"--out", "x.jpg"}, {"x.jpg"}},
      {"output folder does not exist", scene_file(base), {"--out", "nodir/x.png"}, {"nodir"}},
      {"output folder does not exist (exr, stats)", scene_file(base),
       {"--out", "nodir/x.exr", "--stats", "s.json"}, {"nodir"}},
      // Known bug: the image is written before the stats file fails, and stays behind.
      {"stats folder does not exist", scene_file(base), {"--out", "x.png", "--stats", "nodir/s.json"},
       {"nodir"}},
      {"unknown option", scene_file(base), {"--frobnicate", "1"}, {"--frobnicate"}},
      {"option without a value", scene_file(base), {"--size"}, {"--size"}},
      {"bad --bricks", scene_file(base), {"--bricks", "2,x,1"}, {"--bricks"}},
      {"bad --size", scene_file(base), {"--size", "0x32"}, {"--size"}},
      {"--device out of range", scene_file(base), {"--device", "99"}, {"--device"}},
      {"--device matches nothing", scene_file(base), {"--device", "no-such-device"}, {"--device"}},
      {"--method bogus", scene_file(base), {"--method", "bogus"}, {"--method"}},
      {"--error-target out of range", scene_file(base), {"--error-target", "2"}, {"--error-target"}},
      {"--wire bogus", scene_file(base), {"--wire", "zip"}, {"wire format"}},
      {"scattering albedo out of range", scene_file(with(base, P("/light/scattering"), {{"albedo", 2}})), {},
       {"light.scattering.albedo"}},
      {"scattering with an unknown key", scene_file(with(base, P("/light/scattering"), {{"blur", 1}})), {},
       {"light.scattering.blur"}},
      {"--scattering-split bogus", scene_file(base), {"--scattering-split", "both"}, {"--scattering-split"}},
      {"DTVR_KERNEL_DIR missing", scene_file(base), {}, {"DTVR_KERNEL_DIR"},
       "DTVR_KERNEL_DIR=/nonexistent/dtvr_kernels"},
  };
  return cases;
}

// The cases of `dtvr <command>` each end cleanly (check_clean_failure).
void check_bad_inputs(const std::string& command, const std::vector<BadInput>& cases) {
  for (const BadInput& c : cases) {
    DYNAMIC_SECTION(c.name) {
      ScratchDir dir;
      std::vector<std::string> args = {command};
      args = concat(args, c.setup(dir));
      args = concat(args, c.args);
      const auto before = listing(dir.path());
      const RunResult r = run_dtvr(args, dir.path().string(), c.env);
      INFO("case: " << c.name);
      check_clean_failure(r, dir.path(), before, c.keywords);
    }
  }
}

// orbit reads the same scene and options as render, plus its own, and writes --json.
std::vector<BadInput> bad_orbit_inputs() {
  const json base = procedural_scene();
  using P = json::json_pointer;
  const auto plain_file = [base](const ScratchDir& d) {
    write_text(d.file("plain"), "not a folder");
    return scene_file(base)(d);
  };
  const auto folder = [base](const ScratchDir& d) {
    fs::create_directory(d.file("taken"));
    return scene_file(base)(d);
  };
  return {
      {"missing scene file",
       [](const ScratchDir&) { return std::vector<std::string>{"--scene", "nope.json"}; }, {},
       {"nope.json"}},
      {"unknown key", scene_file(with(base, P("/camera/zoom"), 2)), {}, {"camera.zoom"}},
      {"unknown option", scene_file(base), {"--frobnicate", "1"}, {"--frobnicate"}},
      {"--frames 0", scene_file(base), {"--frames", "0"}, {"--frames"}},
      {"--method reference", scene_file(base), {"--method", "reference"}, {"orbit"}},
      {"--json folder does not exist", scene_file(base), {"--json", "nodir/o.json"}, {"nodir"}},
      {"--json under a plain file", plain_file, {"--json", "plain/o.json"}, {"plain"}},
      // Found only when the summary is written, after the frames: nothing may stay behind.
      {"--json names a folder", folder, {"--frames", "1", "--size", "16x16", "--json", "taken"}, {"taken"}},
  };
}

}  // namespace

TEST_CASE("bad input ends with one error line, a non-zero exit and no file", "[cli]") {
  check_bad_inputs("render", bad_inputs());
}

TEST_CASE("bad input to orbit ends with one error line, a non-zero exit and no file", "[cli]") {
  check_bad_inputs("orbit", bad_orbit_inputs());
}

// Under mpirun every rank reads the scene; rank 0 alone reports (SPEC §5's one line), the
// job ends non-zero and no rank writes an image.
// A disk that fills while the image is written, as `ulimit -f` makes it (a shell wrapper
// sets the limit, then becomes dtvr): the one error line says why, no file stays. The CPU
// reference renders it, since PoCL's kernel builds write files past such a limit too.
TEST_CASE("a full disk (ulimit -f) ends with the reason and no file", "[cli]") {
  for (const std::string out : {"x.exr", "x.png"}) {
    DYNAMIC_SECTION(out) {
      ScratchDir dir;
      write_text(dir.file("scene.json"), procedural_scene().dump(2));
      const auto before = listing(dir.path());
      const RunResult r = run_program({"/bin/sh", "-c", "ulimit -f 2 && exec \"$0\" \"$@\"", DTVR_BINARY, "render",
                                       "--scene", "scene.json", "--size", "128x128", "--method", "reference",
                                       "--reference-step", "1", "--out", out},
                                      dir.path().string(), "");
      check_clean_failure(r, dir.path(), before, {out, "File too large"});
    }
  }
}

TEST_CASE("bad input under mpirun -np 2: one error line, from rank 0", "[cli][mpi]") {
  const json base = procedural_scene();
  for (const std::string& command : {"render", "orbit"}) {
    DYNAMIC_SECTION(command) {
      ScratchDir dir;
      write_text(dir.file("scene.json"), with(base, json::json_pointer("/camera/zoom"), 2).dump(2));
      const auto before = listing(dir.path());
      const RunResult r = run_program({DTVR_MPIEXEC, "-np", "2", "--oversubscribe", DTVR_BINARY, command,
                                       "--scene", "scene.json", "--out", "x.png", "--json", "o.json"},
                                      dir.path().string(), kMpiEnv);
      INFO(describe(r));
      CHECK(r.exit_code > 0);
      std::vector<std::string> errors;
      for (const std::string& line : lines_of(r.err))
        if (line.find("dtvr: error: ") != std::string::npos) errors.push_back(line);
      REQUIRE(errors.size() == 1);
      CHECK(errors[0].rfind("dtvr: error: ", 0) == 0);
      CHECK(errors[0].find("camera.zoom") != std::string::npos);
      CHECK(listing(dir.path()) == before);
    }
  }
}


// A scene that names no split uses every rank (host/cli/job_split.h automatic_bricks):
// mpirun -np 2 renders 2 bricks, within 1e-4 of one process (SPEC 6, early termination
// off); a split the scene names, even [1, 1, 1], is kept, and so is one brick for a
// translucent scene whose light spreads sideways (its exact split repeats light work).
TEST_CASE("a scene without a distribution block uses every rank under mpirun", "[cli][mpi]") {
  ScratchDir dir;
  json scene = procedural_scene();
  scene["quality"]["early_termination"] = false;
  write_text(dir.file("auto.json"), scene.dump(2));
  write_text(dir.file("spread.json"),
             with(scene, json::json_pointer("/light/scattering"), json{{"albedo", 0.8}, {"spread", 1.0}}).dump(2));
  scene["distribution"] = {{"bricks", {1, 1, 1}}};
  write_text(dir.file("one.json"), scene.dump(2));
  const std::string cwd = dir.path().string();
  auto bricks_of = [&](const std::vector<std::string>& launcher, const std::string& scene_file, const std::string& out) {
    std::vector<std::string> args = launcher;
    for (const std::string& a : {DTVR_BINARY, "render", "--scene", scene_file.c_str(), "--out", out.c_str(), "--stats", "s.json"})
      args.push_back(a);
    const RunResult r = run_program(args, cwd, kMpiEnv);
    INFO(describe(r));
    REQUIRE(r.exit_code == 0);
    return json::parse(read_file_text(dir.file("s.json")))["bricks"].get<int>();
  };
  const std::vector<std::string> np2 = {DTVR_MPIEXEC, "-np", "2", "--oversubscribe"};
  CHECK(bricks_of({}, "auto.json", "one_process.exr") == 1);
  CHECK(bricks_of(np2, "auto.json", "two_ranks.exr") == 2);
  CHECK(bricks_of(np2, "one.json", "named.exr") == 1);
  CHECK(bricks_of(np2, "spread.json", "spread.exr") == 1);
  const dtvr::Image a = dtvr::read_exr(dir.file("one_process.exr")), b = dtvr::read_exr(dir.file("two_ranks.exr"));
  REQUIRE(a.rgba.size() == b.rgba.size());
  float most = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) most = std::max(most, std::abs(a.rgba[i] - b.rgba[i]));
  CHECK(most <= 1e-4f);
  CHECK(dtvr::read_exr(dir.file("named.exr")).rgba == a.rgba);  // one brick on rank 0: the same image
}

TEST_CASE("unknown or missing command fails with usage", "[cli]") {
  ScratchDir dir;
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{}, {"paint"}}) {
    const RunResult r = run_dtvr(args, dir.path().string());
    INFO(describe(r));
    CHECK(r.exit_code > 0);
    const auto lines = lines_of(r.err);
    REQUIRE(!lines.empty());
    CHECK(lines.back().rfind("dtvr: error: ", 0) == 0);
  }
  CHECK(listing(dir.path()).empty());
}

// --- 5. No OpenCL platform ---

TEST_CASE("no OpenCL device: render and devices fail cleanly", "[cli]") {
  ScratchDir dir;
  ScratchDir vendors("dtvr_cli_vendors_");  // empty: the ICD loader finds no platform
  const std::string env = no_platform_env(vendors.path());
  const auto before = listing(dir.path());
  SECTION("render") {
    const RunResult r = run_dtvr({"render", "--size", "32x32"}, dir.path().string(), env);
    check_clean_failure(r, dir.path(), before, {"no OpenCL device", "pocl"});
  }
  SECTION("render with --stats") {
    const RunResult r = run_dtvr({"render", "--size", "32x32", "--out", "x.exr", "--stats", "s.json"},
                                 dir.path().string(), env);
    check_clean_failure(r, dir.path(), before, {"no OpenCL device", "pocl"});
  }
  SECTION("devices") {
    const RunResult r = run_dtvr({"devices"}, dir.path().string(), env);
    check_clean_failure(r, dir.path(), before, {"no OpenCL device", "pocl"});
    CHECK(r.out.empty());
  }
}

// --- 6. Kernel build failure ---

TEST_CASE("a kernel that does not compile fails with its build log", "[cli]") {
  ScratchDir dir;
  ScratchDir kernels("dtvr_cli_kernels_");
  fs::copy(fs::path(DTVR_SOURCE_DIR) / "kernels", kernels.path(), fs::copy_options::recursive);
  // The slice kernels, which every device and vector width builds.
  {
    REQUIRE(fs::exists(kernels.path() / "slice.cl"));
    std::ofstream out(kernels.path() / "slice.cl", std::ios::app);
    out << "\ndtvr_deliberate_syntax_error here is not OpenCL C;\n";
  }
  const auto before = listing(dir.path());
  const RunResult r = run_dtvr(concat({"render", "--out", "x.png"}, kFast), dir.path().string(),
                               "DTVR_KERNEL_DIR=" + kernels.path().string());
  INFO(describe(r));
  CHECK(r.exit_code > 0);
  const auto lines = lines_of(r.err);
  REQUIRE(lines.size() >= 2);
  // The last line is the one error line; the build log comes before it.
  CHECK(lines.back().rfind("dtvr: error: kernel build failed", 0) == 0);
  CHECK(lines.back().find("slice") != std::string::npos);
  size_t error_lines = 0;
  for (const std::string& l : lines)
    if (l.rfind("dtvr: error: ", 0) == 0) ++error_lines;
  CHECK(error_lines == 1);
  const std::string log = r.err.substr(0, r.err.size() - lines.back().size() - 1);
  CHECK(log.find("dtvr_deliberate_syntax_error") != std::string::npos);
  CHECK(listing(dir.path()) == before);
}

// --- 7. Volumes from files ---

TEST_CASE("a .raw and a gzip .nrrd volume render", "[cli]") {
  ScratchDir dir;
  const int n = 16;
  const std::vector<uint8_t> ball = sphere_voxels(n);
  json scene;
  SECTION("raw") {
    write_raw(dir.file("ball.raw"), ball);
    scene = small_scene({{"file", "ball.raw"}, {"dims", {n, n, n}}, {"type", "uint8"}});
  }
  SECTION("nrrd") {
    write_gzip_nrrd(dir.file("ball.nrrd"), n, ball);
    scene = small_scene({{"file", "ball.nrrd"}, {"dims", {n, n, n}}});
  }
  SECTION("nrrd from another folder") {  // the volume path is relative to the scene file
    fs::create_directories(dir.path() / "data");
    write_gzip_nrrd(dir.file("data/ball.nrrd"), n, ball);
    scene = small_scene({{"file", "ball.nrrd"}});
    write_text(dir.file("data/scene.json"), scene.dump(2));
    const RunResult r = run_dtvr({"render", "--scene", "data/scene.json", "--out", "x.png", "--size", "32x32"},
                                 dir.path().string());
    INFO(describe(r));
    REQUIRE(r.exit_code == 0);
    CHECK(is_png(dir.file("x.png")));
    return;
  }
  write_text(dir.file("scene.json"), scene.dump(2));
  const RunResult r = run_dtvr({"render", "--scene", "scene.json", "--out", "x.exr", "--size", "32x32"},
                               dir.path().string());
  INFO(describe(r));
  REQUIRE(r.exit_code == 0);
  REQUIRE(is_exr(dir.file("x.exr")));
  const dtvr::Image im = dtvr::read_exr(dir.file("x.exr"));
  REQUIRE(im.width == 32);
  REQUIRE(im.height == 32);
  float max_alpha = 0.0f;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) max_alpha = std::max(max_alpha, im.pixel(x, y)[3]);
  CHECK(max_alpha > 0.01f);
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{0, 0}, {31, 0}, {0, 31}, {31, 31}})
    for (int c = 0; c < 4; ++c) {
      INFO("corner " << x << "," << y << " channel " << c);
      CHECK(im.pixel(x, y)[c] == 0.0f);
    }
}

// --- 8. CPU reference ---

TEST_CASE("dtvr render --method reference uses the CPU integrator", "[cli]") {
  ScratchDir dir;
  const RunResult r = run_dtvr(
      {"render", "--method", "reference", "--size", "24x24", "--reference-step", "1", "--out", "r.png",
       "--stats", "s.json"},
      dir.path().string());
  INFO(describe(r));
  REQUIRE(r.exit_code == 0);
  CHECK(is_png(dir.file("r.png")));
  const json s = json::parse(read_file_text(dir.file("s.json")), nullptr, false);
  REQUIRE(!s.is_discarded());
  CHECK(s.value("method", "") == "reference");
}

TEST_CASE("dtvr render --error-target reports the settings the pilot chose", "[cli][planner]") {
  ScratchDir dir;
  const RunResult r = run_dtvr({"render", "--size", "48x48", "--error-target", "0.02", "--stats", "s.json"},
                               dir.path().string());
  INFO(describe(r));
  REQUIRE(r.exit_code == 0);
  const json s = json::parse(read_file_text(dir.file("s.json")));
  REQUIRE(s.contains("quality_plan"));
  const json& plan = s["quality_plan"];
  CHECK(plan["target_met"].get<bool>());
  CHECK(plan["predicted_rms"].get<double>() <= 0.02);
  // The frame was rendered with what the plan says.
  CHECK(s["slice_spacing"].get<double>() == Approx(plan["slice_spacing"].get<double>()));
  CHECK(s["light_resolution"].get<int>() == plan["light_resolution"].get<int>());
}

// --- dtvr info ---

namespace {

// The rows of the text histogram: lines that begin with "  0." or "  1." (bin edges).
int histogram_rows(const std::string& out) {
  int rows = 0;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("  0.", 0) == 0) ++rows;
  return rows;
}

}  // namespace

TEST_CASE("dtvr info reports a volume file: dims, type, ranges, histogram and memory", "[cli][info]") {
  ScratchDir dir;
  write_gzip_nrrd(dir.file("ball.nrrd"), 16, sphere_voxels(16));
  const RunResult r = run_dtvr({"info", "ball.nrrd"}, dir.path().string());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("dims:     16 x 16 x 16 (4096 voxels)"));
  CHECK_THAT(r.out, Catch::Contains("type:     uint8"));
  CHECK_THAT(r.out, Catch::Contains("values:   min 0, max 200"));
  CHECK_THAT(r.out, Catch::Contains("TF range: [0, 255] (SPEC 1: the whole uint8 range)"));
  CHECK(histogram_rows(r.out) == 16);
  // 200/255 = 0.784 falls in bin 12 (0.750-0.812); the ball is ~18% of the voxels.
  CHECK_THAT(r.out, Catch::Contains("0.750-0.812  ") && Catch::Contains("#"));
  CHECK_THAT(r.out, Catch::Contains("memory:   4.0 KiB of voxels (uint8 a voxel)"));
  CHECK_THAT(r.out, Catch::Contains("on one device (uchar a voxel)"));
  CHECK_THAT(r.out, Catch::Contains("reading:  one pass over the gzip stream"));  // it cannot be read box by box
  CHECK_THAT(r.out, !Catch::Contains("ranks:"));
}

TEST_CASE("dtvr info reads a raw NRRD from its file, as the ranks of a job read their bricks", "[cli][info]") {
  ScratchDir dir;
  const std::vector<uint8_t> voxels = sphere_voxels(16);
  write_text(dir.file("ball.nrrd"), "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\nencoding: raw\n\n" +
                                        std::string(voxels.begin(), voxels.end()));
  const RunResult r = run_dtvr({"info", "ball.nrrd", "--np", "2"}, dir.path().string());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("values:   min 0, max 200"));  // scanned from the file
  CHECK_THAT(r.out, Catch::Contains("0.750-0.812  ") && Catch::Contains("#"));
  CHECK_THAT(r.out, Catch::Contains("reading:  brick by brick"));
  CHECK_THAT(r.out, !Catch::Contains("every rank loads the whole volume"));
}

TEST_CASE("dtvr info --np plans the brick split and each rank's share", "[cli][info]") {
  ScratchDir dir;
  write_gzip_nrrd(dir.file("ball.nrrd"), 16, sphere_voxels(16));
  const RunResult r = run_dtvr({"info", "ball.nrrd", "--np", "4"}, dir.path().string());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("ranks:    4, bricks 2,2,1 (suggested)"));
  for (int rank = 0; rank < 4; ++rank)
    CHECK_THAT(r.out, Catch::Contains("rank " + std::to_string(rank) + ": bricks [" + std::to_string(rank) +
                                      "], 25.0% of the voxels"));
  const RunResult given = run_dtvr({"info", "ball.nrrd", "--np", "2", "--bricks", "1,1,4"}, dir.path().string());
  REQUIRE(given.exit_code == 0);
  CHECK_THAT(given.out, Catch::Contains("ranks:    2, bricks 1,1,4 (given)"));
  CHECK_THAT(given.out, Catch::Contains("rank 0: bricks [") && Catch::Contains("50.0% of the voxels"));
}

TEST_CASE("dtvr info reads a scene: its volume, its range and its bricks", "[cli][info]") {
  ScratchDir dir;
  write_gzip_nrrd(dir.file("ball.nrrd"), 16, sphere_voxels(16));
  json scene = small_scene({{"file", "ball.nrrd"}, {"range", {0, 400}}});
  scene["distribution"] = {{"bricks", {2, 1, 1}}};
  write_text(dir.file("s.json"), scene.dump());
  const RunResult r = run_dtvr({"info", "s.json", "--np", "2"}, dir.path().string());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("TF range: [0, 400] (the scene's volume.range)"));
  CHECK_THAT(r.out, Catch::Contains("0.500-0.562  ") && Catch::Contains("bricks 2,1,1 (given)"));
}

TEST_CASE("dtvr info without a file, with a missing one or a bad --np fails in one line", "[cli][info]") {
  ScratchDir dir;
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"info"}, {"info", "--np", "2"}, {"info", "none.nrrd"}, {"info", "x.nrrd", "--np", "0"}}) {
    const RunResult r = run_dtvr(args, dir.path().string());
    CHECK(r.exit_code == 1);
    CHECK(r.out.empty());
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_THAT(r.err, Catch::StartsWith("dtvr: error: "));
  }
  CHECK_THAT(run_dtvr({"info", "none.nrrd"}, dir.path().string()).err, Catch::Contains("none.nrrd: no such file"));
}
