// The compositing strategies of compositing.h. They share everything but their exchange
// pattern: the header exchange (who is at which visibility position), the typed
// send/recv of pixel pieces, the backend that composes them, and the gather of finished
// pieces on the root. Each strategy returns where the finished pieces lie.
#include "comm/compositing.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>

#include "host/core/error.h"
#include "comm/partition.h"
#include "comm/wire_format.h"

namespace dtvr {

const char* composite_strategy_name(CompositeStrategy s) {
  switch (s) {
    case CompositeStrategy::ParallelPipeline: return "pipeline";
    case CompositeStrategy::DirectSend: return "direct";
    case CompositeStrategy::BinarySwap: return "binary-swap";
  }
  return "?";
}

const std::vector<CompositeStrategy>& all_composite_strategies() {
  static const std::vector<CompositeStrategy> all = {
      CompositeStrategy::ParallelPipeline, CompositeStrategy::DirectSend, CompositeStrategy::BinarySwap};
  return all;
}

CompositeStrategy parse_composite_strategy(const std::string& name) {
  for (CompositeStrategy s : all_composite_strategies())
    if (name == composite_strategy_name(s)) return s;
  throw Error("compositing strategy \"" + name + "\": expected pipeline, direct or binary-swap");
}

namespace {

// Tags of the phases, apart so that a message can never be taken for another phase's
// (messages of one phase from one source arrive in order, which the phases rely on).
// Below 1024: BrickNetwork packs brick ids into the tag above that.
enum Tag : int { kTagHeader = 0x380, kTagRing, kTagDirect, kTagFold, kTagSwap, kTagGather };

// A finished piece of the composite and the rank that holds it.
struct Piece {
  int rank;
  PixelRange pixels;
};

// What a rank knows about the group once the headers are exchanged.
struct Group {
  Communicator& comm;
  ComposeBackend& backend;
  int n, rank, position, root;
  int width, height;
  std::vector<int> rank_at;  // rank_at[visibility position]
  WireFormat wire = WireFormat::Dense;
  int steps = 0;

  size_t pixels() const { return size_t(width) * size_t(height); }
  std::string where() const { return "composite: rank " + std::to_string(rank) + ": "; }

  // Pieces of this rank's layer, read from the backend, as one message; `extra` (another
  // accumulator of the same piece) is appended.
  void send_piece(int dest, int tag, PixelRange r, const std::vector<float>* extra = nullptr) {
    std::vector<float> message = backend.read(r.begin, r.count);
    if (extra) message.insert(message.end(), extra->begin(), extra->end());
    const std::vector<uint8_t> bytes = encode_values(message.data(), message.size() / 4, 4, 0.0f, wire);
    comm.send(dest, tag, bytes.data(), bytes.size());
  }
  // The next message from `src` as `floats` floats; a size mismatch means the peers
  // disagree on the partition, which must not pass silently.
  std::vector<float> recv_floats(int src, int tag, size_t floats) {
    const std::vector<uint8_t> bytes = comm.recv(src, tag);
    std::vector<float> out(floats);
    decode_values(bytes.data(), bytes.size(), out.data(), floats / 4, 4, 0.0f, wire,
                  where() + "message from rank " + std::to_string(src) + " (tag " + std::to_string(tag) + ")");
    return out;
  }
  // Receives a piece from `src` and composes it into the layer.
  void recv_compose(int src, int tag, PixelRange r, bool incoming_in_front) {
    const std::vector<float> in = recv_floats(src, tag, r.count * 4);
    backend.compose(r.begin, in.data(), r.count, incoming_in_front);
  }
};

// Every rank tells every other its (order, width, height); all ranks then hold the same
// table and check it alike, so bad arguments fail everywhere instead of leaving some
// ranks waiting for a message that never comes.
Group exchange_header(Communicator& comm, ComposeBackend& backend, const Image& layer, int order,
                      int root) {
  const int n = comm.size(), rank = comm.rank();
  if (layer.width < 0 || layer.height < 0 || layer.rgba.size() != size_t(layer.width) * layer.height * 4)
    throw Error("composite: rank " + std::to_string(rank) + ": layer of " + std::to_string(layer.width) + "x" +
                std::to_string(layer.height) + " holds " + std::to_string(layer.rgba.size()) + " floats");
  const int32_t mine[3] = {order, layer.width, layer.height};
  for (int r = 0; r < n; ++r)
    if (r != rank) comm.send(r, kTagHeader, mine, sizeof mine);
  std::vector<std::array<int32_t, 3>> all(n);
  for (int r = 0; r < n; ++r) {
    if (r == rank) {
      all[r] = {mine[0], mine[1], mine[2]};
      continue;
    }
    const std::vector<uint8_t> m = comm.recv(r, kTagHeader);
    if (m.size() != sizeof mine)
      throw Error("composite: rank " + std::to_string(rank) + ": bad header from rank " + std::to_string(r));
    std::memcpy(all[r].data(), m.data(), sizeof mine);
  }
  Group g{comm, backend, n, rank, order, root, layer.width, layer.height, std::vector<int>(n, -1)};
  if (root < 0 || root >= n)
    throw Error(g.where() + "root " + std::to_string(root) + " is not a rank of a group of " + std::to_string(n));
  for (int r = 0; r < n; ++r) {
    const int o = all[r][0];
    if (o < 0 || o >= n)
      throw Error(g.where() + "rank " + std::to_string(r) + " has order " + std::to_string(o) +
                  ", outside 0.." + std::to_string(n - 1));
    if (g.rank_at[o] >= 0)
      throw Error(g.where() + "ranks " + std::to_string(g.rank_at[o]) + " and " + std::to_string(r) +
                  " both have order " + std::to_string(o) + ": orders must be a permutation");
    g.rank_at[o] = r;
    if (all[r][1] != layer.width || all[r][2] != layer.height)
      throw Error(g.where() + "rank " + std::to_string(r) + " has a " + std::to_string(all[r][1]) + "x" +
                  std::to_string(all[r][2]) + " layer, this rank " + std::to_string(layer.width) + "x" +
                  std::to_string(layer.height));
  }
  return g;
}

int mod(int a, int n) { return ((a % n) + n) % n; }

// Listing 1 with two accumulators after the wrap (see compositing.h). The composed
// strips are kept in the backend's layer: the strip a position sends at step j is the
// one it received and composed at step j-1, exactly as in the listing.
std::vector<Piece> parallel_pipeline(Group& g) {
  const int n = g.n, p = g.position;
  const int next = g.rank_at[mod(p + 1, n)], prev = g.rank_at[mod(p - 1, n)];
  auto strip = [&](int k) { return strip_pixels(g.width, g.height, n, k); };
  // back[k]: the back accumulator of strip k while the strip is in its front run here.
  std::vector<std::vector<float>> back(n);
  for (int j = 0; j < n - 1; ++j) {
    const int s = mod(p - j, n), r = mod(p - j - 1, n);
    // Strip s has wrapped before reaching p exactly when p < s: then both accumulators go.
    g.send_piece(next, kTagRing, strip(s), p < s ? &back[s] : nullptr);
    if (p < s) std::vector<float>().swap(back[s]);

    const PixelRange rr = strip(r);
    const size_t floats = rr.count * 4;
    const bool two = p >= 1 && p < r;  // arriving in the front run, after the wrap
    std::vector<float> in = g.recv_floats(prev, kTagRing, two ? 2 * floats : floats);
    if (p > r) {
      g.backend.compose(rr.begin, in.data(), rr.count, true);  // back run: under the accumulator
    } else if (p == 0) {
      back[r] = std::move(in);  // the wrap: our own strip starts the front accumulator
    } else {
      g.backend.compose(rr.begin, in.data(), rr.count, true);  // front run
      back[r].assign(in.begin() + floats, in.end());
    }
    if (j == n - 2 && r > 0)  // strip r is finished here: front OVER back
      g.backend.compose(rr.begin, back[r].data(), rr.count, false);
  }
  g.steps += n - 1;
  std::vector<Piece> pieces;
  for (int k = 0; k < n; ++k) pieces.push_back({g.rank_at[pipeline_final_position(k, n)], strip(k)});
  return pieces;
}

std::vector<Piece> direct_send(Group& g) {
  const int n = g.n, p = g.position;
  auto strip = [&](int k) { return strip_pixels(g.width, g.height, n, k); };
  for (int k = 0; k < n; ++k)
    if (k != p) g.send_piece(g.rank_at[k], kTagDirect, strip(k));
  // Our own strip is the start; positions behind go under it one by one, then those in
  // front over it, nearest first: associativity makes this L_0 over ... over L_{n-1}.
  for (int q = p + 1; q < n; ++q) g.recv_compose(g.rank_at[q], kTagDirect, strip(p), false);
  for (int q = p - 1; q >= 0; --q) g.recv_compose(g.rank_at[q], kTagDirect, strip(p), true);
  if (n > 1) g.steps += 1;
  std::vector<Piece> pieces;
  for (int k = 0; k < n; ++k) pieces.push_back({g.rank_at[k], strip(k)});
  return pieces;
}

std::vector<Piece> binary_swap(Group& g) {
  const int n = g.n, p = g.position;
  const int m = largest_power_of_two_at_most(n);
  const PixelRange all{0, g.pixels()};
  if (fold_count(n) > 0) {
    // Fold: the back member of each of the first pairs hands its whole layer forward.
    if (p < 2 * fold_count(n)) {
      if (p % 2) g.send_piece(g.rank_at[p - 1], kTagFold, all);
      else g.recv_compose(g.rank_at[p + 1], kTagFold, all, false);
    }
    g.steps += 1;
  }
  const int v = swap_virtual_position(p, n);
  int rounds = 0;
  for (int bit = 1; bit < m; bit <<= 1, ++rounds) {
    if (v < 0) continue;  // folded away: only counts the rounds
    const PixelRange common = swap_region(g.pixels(), m, v, rounds);
    const bool in_front = !(v & bit);
    const int partner = g.rank_at[swap_position(v ^ bit, n)];
    g.send_piece(partner, kTagSwap, in_front ? upper_half(common) : lower_half(common));
    g.recv_compose(partner, kTagSwap, in_front ? lower_half(common) : upper_half(common), !in_front);
  }
  g.steps += rounds;
  std::vector<Piece> pieces;
  for (int w = 0; w < m; ++w) pieces.push_back({g.rank_at[swap_position(w, n)], swap_region(g.pixels(), m, w, rounds)});
  return pieces;
}

// Sends this rank's finished pieces to the root, which assembles the image.
Image gather(Group& g, const std::vector<Piece>& pieces) {
  if (g.n > 1) g.steps += 1;
  if (g.rank != g.root) {
    for (const Piece& piece : pieces)
      if (piece.rank == g.rank) g.send_piece(g.root, kTagGather, piece.pixels);
    return Image();
  }
  Image out(g.width, g.height);
  for (const Piece& piece : pieces) {
    float* dst = out.rgba.data() + piece.pixels.begin * 4;
    if (piece.rank == g.root) {
      g.backend.read(piece.pixels.begin, piece.pixels.count, dst);
    } else {
      const std::vector<float> in = g.recv_floats(piece.rank, kTagGather, piece.pixels.count * 4);
      std::copy(in.begin(), in.end(), dst);
    }
  }
  return out;
}

// The default clock of CompositeStats.
double steady_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

Image composite(Communicator& comm, const Image& layer, int order, CompositeStrategy strategy,
                int root, ComposeBackend& backend, CompositeStats* stats, WireFormat wire) {
  double (*clock_ms)() = stats && stats->clock_ms ? stats->clock_ms : steady_ms;
  const double start = clock_ms();
  const uint64_t bytes_before = comm.bytes_sent();
  Group g = exchange_header(comm, backend, layer, order, root);
  g.wire = wire;
  backend.load_layer(layer.rgba.data(), g.pixels());
  std::vector<Piece> pieces;
  switch (strategy) {
    case CompositeStrategy::ParallelPipeline: pieces = parallel_pipeline(g); break;
    case CompositeStrategy::DirectSend: pieces = direct_send(g); break;
    case CompositeStrategy::BinarySwap: pieces = binary_swap(g); break;
  }
  const double gather_start = clock_ms();
  Image out = gather(g, pieces);
  const double end = clock_ms();
  if (stats) {
    stats->bytes_sent = comm.bytes_sent() - bytes_before;
    stats->ms = end - start;
    stats->gather_ms = end - gather_start;
    stats->steps = g.steps;
  }
  return out;
}

}  // namespace dtvr
