// Unit tests of the comm layer that need no MPI: the partition arithmetic of the
// compositing strategies, and the in-process communicator's contract (order, buffered
// sends, timeouts that name the ranks, abort).
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "host/core/error.h"
#include "comm/local_communicator.h"
#include "comm/partition.h"

using namespace dtvr;

TEST_CASE("row strips tile the image in order, also with more strips than rows", "[comm]") {
  for (int height : {0, 1, 2, 3, 7, 11, 100, 1023}) {
    for (int n = 1; n <= 13; ++n) {
      int next = 0;
      for (int k = 0; k < n; ++k) {
        const RowRange r = strip_rows(height, n, k);
        CHECK(r.begin == next);
        CHECK(r.count() >= height / n);
        CHECK(r.count() <= (height + n - 1) / n);
        next = r.end;
      }
      CHECK(next == height);
    }
  }
  // Listing 1's formula, and 64-bit arithmetic where k * H overflows an int.
  CHECK(strip_rows(11, 3, 1).begin == 3);
  CHECK(strip_rows(11, 3, 1).end == 7);
  CHECK(strip_rows(2, 5, 0).count() == 0);
  CHECK(strip_rows(2, 5, 4).count() == 1);
  CHECK(strip_rows(2000000000, 4, 3).begin == 1500000000);
  const PixelRange p = strip_pixels(13, 11, 3, 2);
  CHECK(p.begin == 7 * 13);
  CHECK(p.count == 4 * 13);
}

TEST_CASE("binary swap folding keeps the visibility order and leaves a power of two", "[comm]") {
  CHECK(largest_power_of_two_at_most(1) == 1);
  CHECK(largest_power_of_two_at_most(7) == 4);
  CHECK(largest_power_of_two_at_most(8) == 8);
  CHECK(fold_count(5) == 1);
  CHECK(fold_count(7) == 3);
  for (int n = 1; n <= 17; ++n) {
    const int m = largest_power_of_two_at_most(n);
    REQUIRE((m & (m - 1)) == 0);
    REQUIRE(m <= n);
    REQUIRE(2 * m > n);
    int last = -1, participants = 0;
    for (int pos = 0; pos < n; ++pos) {
      const int v = swap_virtual_position(pos, n);
      if (v < 0) {
        // A folded-away rank sits right behind the one it hands its layer to.
        CHECK(pos % 2 == 1);
        CHECK(pos < 2 * fold_count(n));
        continue;
      }
      CHECK(v == last + 1);  // order preserved, no gaps
      CHECK(swap_position(v, n) == pos);
      last = v;
      ++participants;
    }
    CHECK(participants == m);
  }
}

TEST_CASE("binary swap regions: partners share a range, final regions tile the image", "[comm]") {
  for (int m : {1, 2, 4, 8, 16}) {
    int log2m = 0;
    while ((1 << log2m) < m) ++log2m;
    for (size_t pixels : {size_t(0), size_t(1), size_t(3), size_t(7), size_t(143), size_t(1024)}) {
      for (int round = 0; round < log2m; ++round)
        for (int v = 0; v < m; ++v) {
          const PixelRange a = swap_region(pixels, m, v, round);
          const PixelRange b = swap_region(pixels, m, v ^ (1 << round), round);
          CHECK(a.begin == b.begin);
          CHECK(a.count == b.count);
          // Halving: the front partner keeps the lower half.
          const PixelRange next = swap_region(pixels, m, v, round + 1);
          const PixelRange expect = (v >> round) & 1 ? upper_half(a) : lower_half(a);
          CHECK(next.begin == expect.begin);
          CHECK(next.count == expect.count);
        }
      std::vector<int> covered(pixels, 0);
      for (int v = 0; v < m; ++v) {
        const PixelRange r = swap_region(pixels, m, v, log2m);
        for (size_t i = r.begin; i < r.end(); ++i) covered[i]++;
      }
      for (size_t i = 0; i < pixels; ++i) CHECK(covered[i] == 1);
    }
  }
}

TEST_CASE("pipeline byte count: hand-checked small cases", "[comm]") {
  // One 4x4 image, 16 bytes a pixel. n = 2 with the root at position 0: strip 0 (2 rows,
  // 128 B) makes 1 hop and ends at position 1, which sends it to the root; strip 1 makes
  // 1 hop (the wrap) and ends at position 0, the root. Headers: 2 * 28 B.
  CHECK(pipeline_bytes(4, 4, 2, 0) == 56 + 128 + 128 + 128);
  // n = 1: nothing moves.
  CHECK(pipeline_bytes(4, 4, 1, 0) == 0);
  // n = 4, one row a strip (64 B). Strip 0: 3 single hops. Strip 1: 1->2, 2->3, 3->0,
  // single. Strip 2: 2->3, 3->0 single, 0->1 double. Strip 3: 3->0 single, 0->1 and 1->2
  // double. The root at position 3 already holds strip 0 and receives the other three.
  CHECK(pipeline_bytes(4, 4, 4, 3) == 12 * 28 + (3 + 3 + 4 + 5) * 64 + 3 * 64);
  CHECK(pipeline_final_position(0, 4) == 3);
  CHECK(pipeline_final_position(1, 4) == 0);
}

TEST_CASE("local communicator: ordered, buffered messages and a barrier", "[comm]") {
  auto group = make_local_group(3);
  REQUIRE(group.size() == 3);
  CHECK(group[2]->rank() == 2);
  CHECK(group[2]->size() == 3);
  // Everyone sends before anyone receives: send must not wait for the receiver.
  for (int r = 0; r < 3; ++r)
    for (int i = 0; i < 3; ++i) {
      const int payload[2] = {r, i};
      group[r]->send((r + 1) % 3, 7, payload, sizeof payload);
    }
  group[0]->send(0, 8, "x", 1);  // to itself
  for (int r = 0; r < 3; ++r)
    for (int i = 0; i < 3; ++i) {
      const std::vector<uint8_t> m = group[r]->recv((r + 2) % 3, 7);
      REQUIRE(m.size() == 2 * sizeof(int));
      int payload[2];
      std::memcpy(payload, m.data(), sizeof payload);
      CHECK(payload[0] == (r + 2) % 3);
      CHECK(payload[1] == i);  // in the order sent
    }
  CHECK(group[0]->recv(0, 8).size() == 1);
  CHECK(group[1]->bytes_sent() == 3 * 2 * sizeof(int));
  group[1]->send(2, 9, nullptr, 0);  // empty messages are messages too
  CHECK(group[2]->recv(1, 9).empty());
  CHECK_THROWS_AS(group[0]->send(3, 0, "x", 1), Error);

  std::vector<std::thread> threads;
  for (int r = 1; r < 3; ++r) threads.emplace_back([&, r] { group[r]->barrier(); group[r]->barrier(); });
  group[0]->barrier();
  group[0]->barrier();
  for (auto& t : threads) t.join();
}

TEST_CASE("local communicator: a recv with no sender times out naming both ranks", "[comm]") {
  setenv("DTVR_COMM_TIMEOUT", "1", 1);
  auto group = make_local_group(2);
  unsetenv("DTVR_COMM_TIMEOUT");
  CHECK(group[0]->timeout_seconds() == 1.0);
  const auto start = std::chrono::steady_clock::now();
  std::string message;
  try {
    group[0]->recv(1, 42);
  } catch (const Error& e) {
    message = e.what();
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(message == "rank 0: no message from rank 1 (tag 42) within 1 s");
  CHECK(s >= 0.9);
  CHECK(s < 3.0);
  CHECK(make_local_group(1)[0]->timeout_seconds() == 60.0);  // the default again

  setenv("DTVR_COMM_TIMEOUT", "soon", 1);
  CHECK_THROWS_WITH(make_local_group(1), Catch::Contains("DTVR_COMM_TIMEOUT"));
  unsetenv("DTVR_COMM_TIMEOUT");
}

TEST_CASE("local communicator: abort wakes a waiting endpoint at once", "[comm]") {
  auto group = make_local_group(2);
  std::string message;
  const auto start = std::chrono::steady_clock::now();
  std::thread waiter([&] {
    try {
      group[1]->recv(0, 1);
    } catch (const Error& e) {
      message = e.what();
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  group[0]->abort("disk full");
  waiter.join();
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < 5.0);
  CHECK(message == "rank 1: rank 0 aborted the group: disk full");
}
