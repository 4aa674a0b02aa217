// MPI test of the compositing strategies (registered with CTest for 1-4 ranks by
// tests/mpi/CMakeLists.txt). Every rank builds its layer from a seed derived from its
// rank, so the root can rebuild all layers and compare the composite of each strategy
// and backend with a serial front-to-back composite, without any extra communication.
// Every rank exits non-zero when any check failed anywhere (the failure count is summed
// over the ranks); a dtvr::Error on a rank aborts the whole job.
//
//   mpi_compositing [--cpu-only]   run the checks (the OpenCL backend too unless --cpu-only)
//   mpi_compositing --test-dead-rank
//       rank 1 never takes part (it sleeps past the timeout). The others must then fail
//       with "no message from rank 1" within DTVR_COMM_TIMEOUT and abort the job, which
//       ends non-zero instead of hanging. Each survivor prints
//       "dead-rank check: <error>" first.
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <thread>

#include "comm/cl_compose_backend.h"
#include "comm/compositing.h"
#include "host/core/error.h"
#include "comm/mpi_communicator.h"
#include "tests/serial_composite.h"

using namespace dtvr;

namespace {

constexpr int kWidth = 37, kHeight = 23;  // odd sizes: strips of unequal height

Image random_layer(int rank, uint32_t round) {
  std::mt19937 rng(1000u + 97u * uint32_t(rank) + round);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image im(kWidth, kHeight);
  for (size_t i = 0; i < im.rgba.size(); i += 4) {
    const float a = u(rng) < 0.2f ? 0.0f : u(rng);
    for (int c = 0; c < 3; ++c) im.rgba[i + c] = a * u(rng);
    im.rgba[i + 3] = a;
  }
  return im;
}

// The same permutation on every rank: a shuffle from a seed all ranks share.
std::vector<int> visibility_order(int n, uint32_t round) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(7u + round);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

// Serial front to back: C = sum_p C_p prod_{q<p} (1 - A_q).
Image reference(int n, const std::vector<int>& order, uint32_t round) {
  std::vector<Image> layers;
  for (int r = 0; r < n; ++r) layers.push_back(random_layer(r, round));
  return dtvr::testing::serial_composite(layers, order);
}

// Sum of `value` over the ranks, on every rank (through rank 0; no <mpi.h> here).
int sum_over_ranks(Communicator& comm, int value) {
  constexpr int kTag = 0x7e00;
  if (comm.rank() != 0) {
    comm.send(0, kTag, &value, sizeof value);
    const std::vector<uint8_t> m = comm.recv(0, kTag);
    std::memcpy(&value, m.data(), sizeof value);
    return value;
  }
  for (int r = 1; r < comm.size(); ++r) {
    const std::vector<uint8_t> m = comm.recv(r, kTag);
    int v = 0;
    std::memcpy(&v, m.data(), sizeof v);
    value += v;
  }
  for (int r = 1; r < comm.size(); ++r) comm.send(r, kTag, &value, sizeof value);
  return value;
}

int run_checks(Communicator& comm, bool cpu_only) {
  const int n = comm.size(), rank = comm.rank();
  CpuComposeBackend cpu;
  std::unique_ptr<ClDevice> device;
  std::unique_ptr<ClComposeBackend> cl;
  if (!cpu_only) {
    device = std::make_unique<ClDevice>(select_device(""));
    cl = std::make_unique<ClComposeBackend>(*device);
  }
  int failures = 0;
  uint32_t round = 0;
  for (ComposeBackend* backend : {static_cast<ComposeBackend*>(&cpu), static_cast<ComposeBackend*>(cl.get())}) {
    if (!backend) continue;
    for (CompositeStrategy s : all_composite_strategies()) {
      ++round;
      const std::vector<int> order = visibility_order(n, round);
      const int root = int(round % uint32_t(n));  // the root moves between runs
      CompositeStats stats;
      const Image out = composite(comm, random_layer(rank, round), order[rank], s, root, *backend, &stats);
      if (rank != root) {
        if (!out.rgba.empty()) {
          std::cerr << "rank " << rank << ": " << composite_strategy_name(s) << " returned an image off the root\n";
          ++failures;
        }
        continue;
      }
      const Image expect = reference(n, order, round);
      float worst = out.width == kWidth && out.height == kHeight ? 0.0f : INFINITY;
      for (size_t i = 0; worst < INFINITY && i < out.rgba.size(); ++i)
        worst = std::max(worst, std::fabs(out.rgba[i] - expect.rgba[i]));
      const bool ok = worst <= 1e-5f;
      failures += ok ? 0 : 1;
      std::cout << (ok ? "ok   " : "FAIL ") << composite_strategy_name(s) << " (" << backend->name()
                << ") on " << n << " ranks, root " << root << ": max difference " << worst << ", "
                << stats.ms << " ms, " << stats.steps << " steps, root sent " << stats.bytes_sent << " B"
                << std::endl;
    }
  }
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  bool cpu_only = false, dead_rank = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cpu-only") cpu_only = true;
    else if (a == "--test-dead-rank") dead_rank = true;
    else {
      std::cerr << "mpi_compositing: unknown argument " << a << "\n";
      return 2;
    }
  }
  mpi_init(&argc, &argv);
  int failures = 0;
  {
    std::unique_ptr<Communicator> comm;
    try {
      comm = make_mpi_communicator();
      if (dead_rank) {
        if (comm->size() < 2) throw Error("--test-dead-rank needs at least 2 ranks");
        if (comm->rank() == 1) {
          // Alive but silent, like a rank stuck in a driver: the others must notice by
          // their timeout. (Finalising early instead leaves this rank in MPI_Finalize's
          // PMIx fence, and Open MPI 4.1's mpirun then sometimes crashes or hangs while
          // tearing the aborted job down.) mpirun kills this rank once another fails.
          std::this_thread::sleep_for(std::chrono::duration<double>(comm->timeout_seconds() + 30));
          return 3;
        }
        try {
          CpuComposeBackend cpu;
          composite(*comm, random_layer(comm->rank(), 0), comm->rank(), CompositeStrategy::ParallelPipeline,
                    0, cpu);
        } catch (const Error& e) {
          std::cout << "dead-rank check: " << e.what() << std::endl;
          comm->abort(e.what());
        }
        std::cerr << "rank " << comm->rank() << ": composite with a dead rank did not fail\n";
        comm->abort("dead rank not detected");
      }
      failures = sum_over_ranks(*comm, run_checks(*comm, cpu_only));
    } catch (const Error& e) {
      // A failed rank cannot take part in the reduction: end the job non-zero now rather
      // than leave the others to time out.
      std::cerr << e.what() << std::endl;
      if (comm) comm->abort(e.what());
      return 1;
    }
  }
  mpi_finalize();
  if (failures) std::cerr << "mpi_compositing: " << failures << " check(s) failed\n";
  return failures ? 1 : 0;
}
