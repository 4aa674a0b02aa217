// `dtvr-bench compare A.exr B.exr`: RMS and maximum absolute difference over RGBA of two
// images of the same size (dtvr's .exr output), as one JSON line, so scripts can check
// what a setting changed (bench/sparse_bench.py compares wire formats with it).
#include "bench/compare_images.h"

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "host/core/error.h"
#include "host/core/image.h"
#include "host/io/image_io.h"
#include "host/methods/reference.h"

namespace dtvr {

int run_compare_images(int argc, char** argv) {
  if (argc != 4) throw Error("compare: expected two .exr files");
  const Image a = read_exr(argv[2]), b = read_exr(argv[3]);
  const ReferenceError e = image_difference(a, b);
  std::printf("%s\n", nlohmann::json{{"rms", e.rms}, {"max_abs", e.max_abs}}.dump().c_str());
  return 0;
}

}  // namespace dtvr
