// dtvr-pingpong: round trips of dtvr's own MPI communicator (comm/mpi_communicator.h)
// between ranks 0 and 1, for the loopback latency and bandwidth of
// bench/platforms/this_machine.xml. Through dtvr's communicator, not raw MPI, because its
// polling receive (yields, then 20-200 us sleeps) is part of what a message costs dtvr.
//   mpirun -np 2 ./build/bench/dtvr-pingpong [--json OUT.json]
// Prints, per message size, the median one-way time over the repetitions.
#include <algorithm>
#include <chrono>
#include <cstring>
#include <iostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "comm/mpi_communicator.h"
#include "host/io/atomic_file.h"

namespace {

double median_one_way_us(dtvr::Communicator& comm, size_t bytes, int reps) {
  std::vector<uint8_t> buf(bytes, 1);
  std::vector<double> times;
  for (int i = 0; i < reps + 2; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    if (comm.rank() == 0) {
      comm.send(1, 7, buf.data(), bytes);
      comm.recv(1, 7);
    } else if (comm.rank() == 1) {
      comm.recv(0, 7);
      comm.send(0, 7, buf.data(), bytes);
    }
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    if (i >= 2) times.push_back(us / 2);  // the first two warm the path up
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  dtvr::mpi_init(&argc, &argv);
  int rc = 0;
  {
    std::unique_ptr<dtvr::Communicator> comm = dtvr::make_mpi_communicator();
    nlohmann::json rows = nlohmann::json::array();
    for (size_t bytes = 16; bytes <= (size_t(16) << 20); bytes *= 4) {
      const double us = median_one_way_us(*comm, bytes, bytes < (1u << 20) ? 200 : 20);
      rows.push_back({{"bytes", bytes}, {"one_way_us", us}});
      if (comm->rank() == 0) std::cout << bytes << " B: " << us << " us one way\n";
    }
    if (comm->rank() == 0 && argc == 3 && std::strcmp(argv[1], "--json") == 0)
      dtvr::write_text_atomically(argv[2], rows.dump(2) + "\n");
    else if (comm->rank() == 0 && argc != 1) {
      std::cerr << "dtvr-pingpong: usage: dtvr-pingpong [--json OUT.json]\n";
      rc = 2;
    }
  }
  dtvr::mpi_finalize();
  return rc;
}
