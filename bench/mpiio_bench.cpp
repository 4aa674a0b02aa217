// dtvr-mpiio-bench: how fast each rank reads the boxes of its bricks (with their one-voxel
// ghost layer) from a raw volume file, three ways (issue #13):
//   pread       RawFileSource, as dtvr reads: positioned reads of row runs
//   independent MPI-IO, a subarray file view per box (MPI_Type_create_subarray), MPI_File_read
//   collective  the same views, MPI_File_read_all (every rank in each round; a rank with
//               fewer bricks reads nothing in the rounds it lacks)
// The bricks are dtvr's (make_bricks) dealt as the renderer deals them without calibration
// (split_job). Prints one JSON line on rank 0: the slowest rank's seconds, bytes read by
// all, and a checksum of every box (the three ways must agree).
//
//   mpirun -np N dtvr-mpiio-bench FILE.nrrd|FILE.raw X Y Z --bricks BX BY BZ --mode M
//
// The voxels are the file's last X*Y*Z bytes (uint8; dtvr-make-volume's NRRD, or a .raw).
#include <mpi.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "host/cli/job_split.h"
#include "host/io/file_bytes.h"
#include "host/io/raw_file_source.h"

using namespace dtvr;

namespace {

struct Args {
  std::string file, mode;
  glm::ivec3 dims{0}, bricks{2};
};

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 5) {
    std::fprintf(stderr, "usage: dtvr-mpiio-bench FILE X Y Z [--bricks BX BY BZ] --mode pread|independent|collective\n");
    std::exit(2);
  }
  a.file = argv[1];
  a.dims = {std::atoi(argv[2]), std::atoi(argv[3]), std::atoi(argv[4])};
  for (int i = 5; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--bricks" && i + 3 < argc) {
      a.bricks = {std::atoi(argv[i + 1]), std::atoi(argv[i + 2]), std::atoi(argv[i + 3])};
      i += 3;
    } else if (arg == "--mode" && i + 1 < argc) {
      a.mode = argv[++i];
    }
  }
  if (a.mode != "pread" && a.mode != "independent" && a.mode != "collective") {
    std::fprintf(stderr, "dtvr-mpiio-bench: --mode pread|independent|collective\n");
    std::exit(2);
  }
  return a;
}

// A subarray file view of box `b` (uint8 voxels, z slowest), starting at `offset`.
void set_box_view(MPI_File fh, MPI_Offset offset, const glm::ivec3& dims, const Brick* b) {
  MPI_Datatype box = MPI_BYTE;
  if (b) {
    const int sizes[3] = {dims.z, dims.y, dims.x};
    const int sub[3] = {b->buf_dims.z, b->buf_dims.y, b->buf_dims.x};
    const int starts[3] = {b->buf_origin.z, b->buf_origin.y, b->buf_origin.x};
    MPI_Type_create_subarray(3, sizes, sub, starts, MPI_ORDER_C, MPI_BYTE, &box);
    MPI_Type_commit(&box);
  }
  MPI_File_set_view(fh, offset, MPI_BYTE, box, "native", MPI_INFO_NULL);
  if (b) MPI_Type_free(&box);
}

uint64_t checksum(const std::vector<uint8_t>& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (uint8_t c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Reads every box of `mine` by `mode`; returns the boxes' combined checksum.
uint64_t read_boxes(const Args& a, uint64_t offset, const std::vector<const Brick*>& mine, int rounds,
                    uint64_t& bytes) {
  uint64_t sum = 0;
  std::vector<uint8_t> buf;
  if (a.mode == "pread") {
    RawFileSource source(a.file, offset, a.dims, VoxelType::UInt8, false);
    for (const Brick* b : mine) {
      buf.resize(size_t(b->buf_dims.x) * b->buf_dims.y * b->buf_dims.z);
      source.read_box(b->buf_origin, b->buf_dims, buf.data());
      sum += checksum(buf);
      bytes += buf.size();
    }
    return sum;
  }
  MPI_File fh;
  if (MPI_File_open(MPI_COMM_WORLD, a.file.c_str(), MPI_MODE_RDONLY, MPI_INFO_NULL, &fh) != MPI_SUCCESS) {
    std::fprintf(stderr, "dtvr-mpiio-bench: cannot open %s\n", a.file.c_str());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  const bool collective = a.mode == "collective";
  for (int r = 0; r < (collective ? rounds : int(mine.size())); ++r) {
    const Brick* b = r < int(mine.size()) ? mine[size_t(r)] : nullptr;
    set_box_view(fh, MPI_Offset(offset), a.dims, b);  // collective over the communicator
    const int count = b ? b->buf_dims.x * b->buf_dims.y * b->buf_dims.z : 0;
    buf.resize(size_t(count));
    if (collective) MPI_File_read_all(fh, buf.data(), count, MPI_BYTE, MPI_STATUS_IGNORE);
    else MPI_File_read(fh, buf.data(), count, MPI_BYTE, MPI_STATUS_IGNORE);
    if (b) {
      sum += checksum(buf);
      bytes += buf.size();
    }
  }
  MPI_File_close(&fh);
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  const Args a = parse(argc, argv);
  Volume shape;
  shape.dims = a.dims;
  const JobSplit split = split_job(shape, a.bricks, ranks);
  std::vector<const Brick*> mine;
  for (int id : split.ranks[size_t(rank)].bricks) mine.push_back(&split.bricks[size_t(id)]);
  int rounds = 0;
  for (const RankShare& s : split.ranks) rounds = std::max(rounds, int(s.bricks.size()));
  const uint64_t offset = file_size_or_fail(a.file) - uint64_t(a.dims.x) * a.dims.y * a.dims.z;

  MPI_Barrier(MPI_COMM_WORLD);
  const auto t0 = std::chrono::steady_clock::now();
  uint64_t bytes = 0;
  const uint64_t sum = read_boxes(a, offset, mine, rounds, bytes);
  MPI_Barrier(MPI_COMM_WORLD);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  uint64_t all_bytes = 0, all_sum = 0;
  MPI_Reduce(&bytes, &all_bytes, 1, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
  MPI_Reduce(&sum, &all_sum, 1, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
  if (rank == 0)
    std::printf("{\"mode\": \"%s\", \"ranks\": %d, \"bricks\": [%d, %d, %d], \"seconds\": %.6f, \"bytes\": %llu, "
                "\"checksum\": \"%016llx\"}\n",
                a.mode.c_str(), ranks, a.bricks.x, a.bricks.y, a.bricks.z, seconds,
                static_cast<unsigned long long>(all_bytes), static_cast<unsigned long long>(all_sum));
  MPI_Finalize();
  return 0;
}
