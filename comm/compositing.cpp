// The compositing strategies of compositing.h. They share everything but their exchange
// pattern: the header exchange (who is at which visibility position), the typed
// send/recv of pixel pieces, the backend that composes them, and the gather of finished
// pieces on the root. Each strategy returns where the finished pieces lie.
#include "comm/compositing.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <memory>

#include "host/core/error.h"
#include "comm/message_fault.h"
#include "comm/partition.h"
#include "comm/wire_format.h"

namespace dtvr {

const char* composite_strategy_name(CompositeStrategy s) {
  switch (s) {
    case CompositeStrategy::ParallelPipeline: return "pipeline";
    case CompositeStrategy::DirectSend: return "direct";
    case CompositeStrategy::BinarySwap: return "binary-swap";
    case CompositeStrategy::Root: return "root";
    case CompositeStrategy::Auto: return "auto";
  }
  return "?";
}

const std::vector<CompositeStrategy>& all_composite_strategies() {
  static const std::vector<CompositeStrategy> all = {
      CompositeStrategy::ParallelPipeline, CompositeStrategy::DirectSend, CompositeStrategy::BinarySwap,
      CompositeStrategy::Root};
  return all;
}

CompositeStrategy parse_composite_strategy(const std::string& name) {
  for (CompositeStrategy s : all_composite_strategies())
    if (name == composite_strategy_name(s)) return s;
  if (name == composite_strategy_name(CompositeStrategy::Auto)) return CompositeStrategy::Auto;
  throw Error("compositing strategy \"" + name + "\": expected auto, pipeline, direct, binary-swap or root");
}

CompositeStrategy resolve_strategy(CompositeStrategy s, int n) {
  if (s != CompositeStrategy::Auto) return s;
  constexpr int kRootUpTo = 6;
  if (n <= kRootUpTo) return CompositeStrategy::Root;
  // Binary swap folds a group that is not a power of two first (one whole layer a pair).
  const bool power_of_two = (n & (n - 1)) == 0;
  return power_of_two ? CompositeStrategy::BinarySwap : CompositeStrategy::DirectSend;
}

namespace {

// Tags of the phases, apart so that a message can never be taken for another phase's
// (messages of one phase from one source arrive in order, which the phases rely on).
// Below 1024: BrickNetwork packs brick ids into the tag above that.
enum Tag : int { kTagHeader = 0x380, kTagRing, kTagDirect, kTagFold, kTagSwap, kTagGather, kTagRoot, kTagRootVerdict };

// A finished piece of the composite and the rank that holds it: a rectangle (pipeline,
// direct send) or a pixel range (binary swap, whose halves need not be whole rows).
struct Piece {
  int rank;
  PixelRect rect;
  PixelRange range;
  bool is_rect;
};

// What a rank knows about the group once the headers are exchanged.
struct Group {
  Communicator& comm;
  ComposeBackend& backend;
  int n, rank, position, root;
  int width, height;
  std::vector<int> rank_at;          // rank_at[visibility position]
  std::vector<PixelRect> rect_at;    // where the layer at each position can be non-empty
  WireFormat wire = WireFormat::Dense;
  int steps = 0;
  std::vector<uint8_t>* inbox = nullptr;  // the last message received (of backend.scratch())
  size_t inbox_size = 0;
  std::vector<float>* scratch = nullptr;  // its decoded floats, or pixels being packed

  std::vector<uint8_t>& message_buffer(int i) {
    auto& m = backend.scratch().messages;
    if (m.size() <= size_t(i)) m.resize(size_t(i) + 1);
    return m[i];
  }

  size_t pixels() const { return size_t(width) * size_t(height); }
  std::string where() const { return "composite: " + comm.peer_name(rank) + ": "; }
  PixelRect strip(int k) const { return strip_rect(width, height, n, k); }
  // The part of strip k that the layers at positions a..b can have made non-empty.
  PixelRect reach(int k, int a, int b) const {
    PixelRect u;
    for (int q = a; q <= b; ++q) u = bounding(u, rect_at[q]);
    return intersect(u, strip(k));
  }

  // `floats` floats, written by `fill`, as one message in the wire format, after the
  // bytes of `prefix` when given; dense ones are packed straight into the message.
  template <class Fill, class Prefix = int>
  void send_floats(int dest, int tag, size_t floats, Fill fill, const Prefix* prefix = nullptr) {
    const size_t head = prefix ? sizeof *prefix : 0;
    std::vector<uint8_t> bytes;
    if (wire == WireFormat::Dense) {
      bytes = comm.send_buffer(head + floats * sizeof(float));
      bytes.resize(head + floats * sizeof(float));
      fill(reinterpret_cast<float*>(bytes.data() + head));
    } else {
      scratch->resize(floats);
      fill(scratch->data());
      bytes = encode_values(scratch->data(), floats / 4, 4, 0.0f, wire);
      if (head) bytes.insert(bytes.begin(), head, uint8_t(0));  // room for the prefix
    }
    if (prefix) std::memcpy(bytes.data(), prefix, head);
    corrupt_message_for_test(bytes, "composite");
    comm.send(dest, tag, std::move(bytes));
  }
  // The layer's pixels in `r`, then `extra` (another accumulator of the same strip). No
  // message at all when both are empty: the receiver knows that from the rectangles.
  void send_rect(int dest, int tag, const PixelRect& r, const std::vector<float>* extra = nullptr) {
    const size_t own = r.pixels() * 4, more = extra ? extra->size() : 0;
    if (own + more == 0) return;
    send_floats(dest, tag, own + more, [&](float* out) {
      backend.read_rect(r, out);
      if (more) std::copy(extra->begin(), extra->end(), out + own);
    });
  }
  void send_range(int dest, int tag, PixelRange r) {
    send_floats(dest, tag, r.count * 4, [&](float* out) { backend.read(r.begin, r.count, out); });
  }
  // The next message from `src` as `floats` floats, valid until the next receive; none
  // when `floats` is 0 and `may_skip` (nothing was sent). A size mismatch means the peers
  // disagree on the partition, which must not pass silently.
  const float* recv_floats(int src, int tag, size_t floats, bool may_skip = true) {
    if (floats == 0 && may_skip) return nullptr;
    inbox = &message_buffer(0);
    inbox_size = comm.recv_into(src, tag, *inbox);
    return unpack(src, tag, floats);
  }
  // The floats of `inbox` after its first `skip` bytes (see recv_floats).
  const float* unpack(int src, int tag, size_t floats, size_t skip = 0) {
    const std::string what = where() + "message from " + comm.peer_name(src) + " (tag " + std::to_string(tag) + ")";
    const uint8_t* bytes = inbox->data() + skip;
    const size_t size = inbox_size - skip;
    if (wire == WireFormat::Dense) {
      if (size != floats * sizeof(float))
        throw Error(what + ": message has " + std::to_string(size) + " bytes, expected " +
                    std::to_string(floats * sizeof(float)));
      return reinterpret_cast<const float*>(bytes);
    }
    scratch->resize(floats);
    decode_values(bytes, size, scratch->data(), floats / 4, 4, 0.0f, wire, what);
    return scratch->data();
  }
  // Receives the pixels of `r` from `src` and composes them into the layer.
  void recv_compose(int src, int tag, const PixelRect& r, bool incoming_in_front) {
    if (r.empty()) return;
    backend.compose_rect(r, recv_floats(src, tag, r.pixels() * 4), incoming_in_front);
  }
  void recv_compose(int src, int tag, PixelRange r, bool incoming_in_front) {
    const float* in = recv_floats(src, tag, r.count * 4, false);
    backend.compose(r.begin, in, r.count, incoming_in_front);
  }
};

// Every rank tells every other its (order, width, height, valid rectangle); all ranks
// then hold the same table and check it alike, so bad arguments fail everywhere instead
// of leaving some ranks waiting for a message that never comes.
constexpr int kHeaderInts = 7;
using Header = std::array<int32_t, kHeaderInts>;

// Up to kAllToAllHeadersUpTo ranks (partition.h) the headers go all to all in one round
// (n(n-1) messages of 28 bytes), and direct send carries them in its pieces; beyond, they
// go by Bruck's allgather (ceil(log2 n) rounds, n of them a round), and direct send sends
// only the pieces some framelet reaches. At hundreds of ranks the n(n-1) small messages
// are most of what a frame's compositing sends and waits for (docs/simulation.md, "256
// nodes and beyond"); at a few, one round is cheaper than several.

std::string bad_header(const Communicator& comm, int from) {
  return "composite: " + comm.peer_name(comm.rank()) + ": bad header from " + comm.peer_name(from);
}

// Bruck's allgather: in round k, rank r sends the headers it holds of ranks r, r+1, ...
// (at most 2^k) to rank r - 2^k and appends those of rank r + 2^k (mod n).
std::vector<Header> allgather_headers(Communicator& comm, const Header& mine) {
  const int n = comm.size(), me = comm.rank();
  std::vector<Header> held = {mine};  // held[i]: the header of rank (me + i) mod n
  for (int d = 1; d < n; d *= 2) {
    const size_t count = size_t(std::min(d, n - d)), bytes = count * sizeof(Header);
    comm.send((me - d + n) % n, kTagHeader, held.data(), bytes);
    const int from = (me + d) % n;
    const std::vector<uint8_t> m = comm.recv(from, kTagHeader);
    if (m.size() != bytes) throw Error(bad_header(comm, from));
    held.resize(held.size() + count);
    std::memcpy(held.data() + held.size() - count, m.data(), bytes);
  }
  std::vector<Header> all(n);
  for (int i = 0; i < n; ++i) all[(me + i) % n] = held[i];
  return all;
}

// The header round of the pipeline and binary swap (direct send's headers travel in its
// pieces up to kAllToAllHeadersUpTo ranks).
std::vector<Header> share_headers(Communicator& comm, const Header& mine) {
  const int n = comm.size(), rank = comm.rank();
  if (n > kAllToAllHeadersUpTo) return allgather_headers(comm, mine);
  for (int r = 0; r < n; ++r)
    if (r != rank) comm.send(r, kTagHeader, mine.data(), sizeof mine);
  std::vector<Header> all(n);
  for (int r = 0; r < n; ++r) {
    if (r == rank) {
      all[r] = mine;
      continue;
    }
    const std::vector<uint8_t> m = comm.recv(r, kTagHeader);
    if (m.size() != sizeof mine) throw Error(bad_header(comm, r));
    std::memcpy(all[r].data(), m.data(), sizeof mine);
  }
  return all;
}


Header make_header(int order, int width, int height, const PixelRect& valid) {
  return {order, width, height, valid.x0, valid.y0, valid.x1, valid.y1};
}

// The group as every rank's header describes it, checked alike on every rank.
Group check_headers(Communicator& comm, ComposeBackend& backend, const std::vector<Header>& all, int root) {
  const int n = comm.size(), me = comm.rank();
  const int width = all[me][1], height = all[me][2];
  Group g{comm, backend, n, me, all[me][0], root, width, height, std::vector<int>(n, -1),
          std::vector<PixelRect>(n), WireFormat::Dense, 0, nullptr, 0, &backend.scratch().floats};
  if (root < 0 || root >= n)
    throw Error(g.where() + "root " + std::to_string(root) + " is not a rank of a group of " + std::to_string(n));
  for (int r = 0; r < n; ++r) {
    const int o = all[r][0];
    if (o < 0 || o >= n)
      throw Error(g.where() + comm.peer_name(r) + " has order " + std::to_string(o) +
                  ", outside 0.." + std::to_string(n - 1));
    if (g.rank_at[o] >= 0)
      throw Error(g.where() + comm.peer_name(g.rank_at[o]) + " and " + comm.peer_name(r) +
                  " both have order " + std::to_string(o) + ": orders must be a permutation");
    g.rank_at[o] = r;
    if (all[r][1] != width || all[r][2] != height)
      throw Error(g.where() + comm.peer_name(r) + " has a " + std::to_string(all[r][1]) + "x" +
                  std::to_string(all[r][2]) + " layer, this rank " + std::to_string(width) + "x" +
                  std::to_string(height));
    const PixelRect v{all[r][3], all[r][4], all[r][5], all[r][6]};
    if (!v.empty() && (v.x0 < 0 || v.y0 < 0 || v.x1 > width || v.y1 > height))
      throw Error(g.where() + comm.peer_name(r) + " has a valid rectangle outside its layer");
    g.rect_at[o] = v.empty() ? PixelRect{} : v;
  }
  return g;
}

int mod(int a, int n) { return ((a % n) + n) % n; }

void append_bytes(std::vector<uint8_t>& out, const void* data, size_t bytes) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  out.insert(out.end(), p, p + bytes);
}

// Listing 1 with two accumulators after the wrap (see compositing.h). The composed
// strips are kept in the backend's layer: the strip a position sends at step j is the
// one it received and composed at step j-1, exactly as in the listing. Every message
// holds only what the layers it has passed can have made non-empty (Group::reach).
std::vector<Piece> parallel_pipeline(Group& g) {
  const int n = g.n, p = g.position;
  const int next = g.rank_at[mod(p + 1, n)], prev = g.rank_at[mod(p - 1, n)];
  // back[k]: the back accumulator of strip k (positions k..n-1, packed pixels of
  // reach(k, k, n-1)) while the strip is in its front run here.
  std::vector<std::vector<float>> back(n);
  for (int j = 0; j < n - 1; ++j) {
    const int s = mod(p - j, n), r = mod(p - j - 1, n);
    // Strip s has wrapped before reaching p exactly when p < s: then both accumulators go.
    if (p < s) {
      g.send_rect(next, kTagRing, g.reach(s, 0, p), &back[s]);
      std::vector<float>().swap(back[s]);
    } else {
      g.send_rect(next, kTagRing, g.reach(s, s, p));
    }
    const PixelRect whole_back = g.reach(r, r, n - 1);
    if (p > r) {  // back run: under the accumulator
      g.recv_compose(prev, kTagRing, g.reach(r, r, p - 1), true);
    } else if (p == 0) {  // the wrap: our own strip starts the front accumulator
      const float* in = g.recv_floats(prev, kTagRing, whole_back.pixels() * 4);
      back[r].assign(in, in + whole_back.pixels() * 4);
    } else {  // front run
      const PixelRect front = g.reach(r, 0, p - 1);
      const size_t f = front.pixels() * 4, b = whole_back.pixels() * 4;
      const float* in = g.recv_floats(prev, kTagRing, f + b);
      g.backend.compose_rect(front, in, true);
      back[r].assign(in + f, in + f + b);
    }
    if (j == n - 2 && r > 0)  // strip r is finished here: front OVER back
      g.backend.compose_rect(whole_back, back[r].data(), false);
  }
  g.steps += n - 1;
  std::vector<Piece> pieces;
  for (int k = 0; k < n; ++k)
    pieces.push_back({g.rank_at[pipeline_final_position(k, n)], g.reach(k, 0, n - 1), {}, true});
  return pieces;
}

// A rank's layer as the piece messages of direct send and the root strategy see it:
// the caller's pixels of `valid`, on the host, never changed here, so pieces for other
// ranks are packed straight from them.
struct HostLayer {
  const float* rows;
  size_t pitch;
  PixelRect valid;
  bool ok;  // `valid` lies inside the layer: a bad one sends no pixels and fails the header check
  const float* row_of(int y, int x) const {
    return rows + size_t(y - valid.y0) * pitch + size_t(x - valid.x0) * 4;
  }
  PixelRect part(const PixelRect& r) const { return ok ? intersect(valid, r) : PixelRect{}; }
};

HostLayer host_layer(const Header& mine, const float* rows, size_t pitch) {
  const PixelRect valid{mine[3], mine[4], mine[5], mine[6]};
  const bool ok = valid.empty() || (valid.x0 >= 0 && valid.y0 >= 0 && valid.x1 <= mine[1] && valid.y1 <= mine[2]);
  return {rows, pitch, valid, ok};
}

// The group before any header is checked: enough to send and receive.
Group unchecked_group(Communicator& comm, ComposeBackend& backend, const Header& mine, int root, WireFormat wire) {
  return Group{comm, backend, comm.size(), comm.rank(), mine[0], root, mine[1], mine[2], {}, {}, wire, 0,
               nullptr, 0, &backend.scratch().floats};
}

// Sends the layer's pixels in `piece` to `dest`, after this rank's header when `prefix`
// is given.
void send_piece(Group& own, int dest, int tag, const Header* prefix, const HostLayer& layer, const PixelRect& piece) {
  if (own.wire == WireFormat::Dense) {  // appended row by row: no zero-filled buffer first
    const size_t head = prefix ? sizeof *prefix : 0;
    std::vector<uint8_t> bytes = own.comm.send_buffer(head + piece.pixels() * 4 * sizeof(float));
    bytes.clear();
    if (prefix) append_bytes(bytes, prefix->data(), head);
    for (int y = piece.y0; y < piece.y1; ++y)
      append_bytes(bytes, layer.row_of(y, piece.x0), size_t(piece.w()) * 4 * sizeof(float));
    corrupt_message_for_test(bytes, "composite");
    own.comm.send(dest, tag, std::move(bytes));
    return;
  }
  own.send_floats(dest, tag, piece.pixels() * 4, [&](float* out) {
    for (int y = piece.y0; y < piece.y1; ++y)
      std::copy_n(layer.row_of(y, piece.x0), size_t(piece.w()) * 4, out + size_t(y - piece.y0) * piece.w() * 4);
  }, prefix);
}

// Receives one piece message from each rank of `from`, whole, into that rank's message
// buffer; fills in their headers (`all`, ours already there) and returns their sizes.
std::vector<size_t> recv_pieces(Group& own, int tag, const std::vector<int>& from, std::vector<Header>& all) {
  std::vector<size_t> sizes(own.n);
  for (int r : from) {
    std::vector<uint8_t>& m = own.message_buffer(r);
    sizes[r] = own.comm.recv_into(r, tag, m);
    if (sizes[r] < sizeof(Header)) throw Error(own.where() + "bad piece header from " + own.comm.peer_name(r));
    std::memcpy(all[r].data(), m.data(), sizeof(Header));
  }
  return sizes;
}

// The pixels of piece message `sizes[r]` from rank r (after its header), decoded.
const float* piece_pixels(Group& g, int r, int tag, const std::vector<size_t>& sizes, const PixelRect& piece) {
  g.inbox = &g.message_buffer(r);
  g.inbox_size = sizes[r];
  return g.unpack(r, tag, piece.pixels() * 4, sizeof(Header));
}

std::vector<int> ranks_but(int n, int skip) {
  std::vector<int> out;
  for (int r = 0; r < n; ++r)
    if (r != skip) out.push_back(r);
  return out;
}

// Direct send's own strip into the backend: only that part of the layer is composed here.
void load_own_strip(ComposeBackend& backend, const HostLayer& layer, int width, int height, const PixelRect& strip) {
  backend.load_layer(strip.empty() ? layer.rows : layer.row_of(strip.y0, strip.x0), layer.pitch, width, height, strip);
}

// Our own piece of strip `me` is the start; positions behind go under it one by one, then
// those in front over it, nearest first: associativity makes this L_0 over ... over
// L_{n-1}. `take(q, in_front)` composes position q's piece.
template <class Take>
void compose_strip_in_order(const Group& g, Take take) {
  for (int q = g.position + 1; q < g.n; ++q) take(q, false);
  for (int q = g.position - 1; q >= 0; --q) take(q, true);
}

// Direct send in a group larger than kAllToAllHeadersUpTo: the headers first (Bruck's
// allgather), then only the pieces some framelet reaches, without a header: every rank
// knows from the rectangles which pieces to expect. Returns the group, layer loaded.
Group direct_send_after_headers(Communicator& comm, ComposeBackend& backend, const Header& mine,
                                const HostLayer& layer, int root, WireFormat wire) {
  Group g = check_headers(comm, backend, share_headers(comm, mine), root);
  g.wire = wire;
  const int n = g.n, me = g.rank, p = g.position;
  load_own_strip(backend, layer, g.width, g.height, intersect(g.rect_at[p], g.strip(me)));
  for (int k = 0; k < n; ++k) {
    const PixelRect piece = intersect(g.rect_at[p], g.strip(k));
    if (k != me && !piece.empty()) send_piece(g, k, kTagDirect, nullptr, layer, piece);
  }
  compose_strip_in_order(g, [&](int q, bool in_front) {
    g.recv_compose(g.rank_at[q], kTagDirect, intersect(g.rect_at[q], g.strip(me)), in_front);
  });
  if (n > 1) g.steps += 1;
  return g;
}

// Direct send needs no header round of its own: strip k is rank k's (nobody needs the
// visibility order to address a piece), and every piece message starts with its
// sender's header, so every rank still sees every header, and checks them alike,
// before it composes anything. Returns the group; the layer is loaded when valid.
Group direct_send(Communicator& comm, ComposeBackend& backend, const Header& mine, const float* rows, size_t pitch,
                  int root, WireFormat wire) {
  const int n = comm.size(), me = comm.rank(), width = mine[1], height = mine[2];
  const HostLayer layer = host_layer(mine, rows, pitch);
  if (n > kAllToAllHeadersUpTo) return direct_send_after_headers(comm, backend, mine, layer, root, wire);
  Group own = unchecked_group(comm, backend, mine, root, wire);
  if (layer.ok) load_own_strip(backend, layer, width, height, layer.part(strip_rect(width, height, n, me)));
  for (int k = 0; k < n; ++k)
    if (k != me) send_piece(own, k, kTagDirect, &mine, layer, layer.part(strip_rect(width, height, n, k)));
  std::vector<Header> all(n);
  all[me] = mine;
  const std::vector<size_t> sizes = recv_pieces(own, kTagDirect, ranks_but(n, me), all);
  Group g = check_headers(comm, backend, all, root);
  g.wire = wire;
  compose_strip_in_order(g, [&](int q, bool in_front) {
    const PixelRect piece = intersect(g.rect_at[q], strip_rect(width, height, n, me));
    backend.compose_rect(piece, piece_pixels(g, g.rank_at[q], kTagDirect, sizes, piece), in_front);
  });
  if (n > 1) g.steps += 1;
  return g;
}

std::vector<Piece> direct_send_pieces(const Group& g) {
  std::vector<Piece> pieces;
  for (int k = 0; k < g.n; ++k) pieces.push_back({k, g.reach(k, 0, g.n - 1), {}, true});
  return pieces;
}

// Where the layers of the virtual positions that agree with v above bit `rounds` (what v
// holds after that many swap rounds, folded partners included) can be non-empty.
PixelRect swap_reach(const Group& g, int v, int rounds) {
  const int m = largest_power_of_two_at_most(g.n);
  PixelRect u;
  for (int w = 0; w < m; ++w) {
    if ((w >> rounds) != (v >> rounds)) continue;
    const int pos = swap_position(w, g.n);
    u = bounding(u, g.rect_at[pos]);
    if (w < fold_count(g.n)) u = bounding(u, g.rect_at[pos + 1]);
  }
  return u;
}

// Binary swap's halves split pixel counts, not rows, so its pieces stay pixel ranges;
// each is clipped to the rows the sender's layers can reach.
std::vector<Piece> binary_swap(Group& g) {
  const int n = g.n, p = g.position;
  const int m = largest_power_of_two_at_most(n);
  const PixelRange all{0, g.pixels()};
  if (fold_count(n) > 0) {
    // Fold: the back member of each of the first pairs hands its whole layer forward.
    if (p < 2 * fold_count(n)) {
      if (p % 2) g.send_range(g.rank_at[p - 1], kTagFold, clip_to_rows(all, g.width, g.rect_at[p]));
      else g.recv_compose(g.rank_at[p + 1], kTagFold, clip_to_rows(all, g.width, g.rect_at[p + 1]), false);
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
    const PixelRect mine = swap_reach(g, v, rounds), theirs = swap_reach(g, v ^ bit, rounds);
    g.send_range(partner, kTagSwap, clip_to_rows(in_front ? upper_half(common) : lower_half(common), g.width, mine));
    g.recv_compose(partner, kTagSwap,
                   clip_to_rows(in_front ? lower_half(common) : upper_half(common), g.width, theirs), !in_front);
  }
  g.steps += rounds;
  std::vector<Piece> pieces;
  for (int w = 0; w < m; ++w)
    pieces.push_back({g.rank_at[swap_position(w, n)], {},
                      clip_to_rows(swap_region(g.pixels(), m, w, rounds), g.width, swap_reach(g, w, rounds)), false});
  return pieces;
}

// Copies `floats` packed pixels of a finished piece into the image.
void place(Image& out, const Piece& piece, const float* in) {
  if (!piece.is_rect) {
    std::copy_n(in, piece.range.count * 4, out.rgba.data() + piece.range.begin * 4);
    return;
  }
  const PixelRect& r = piece.rect;
  for (int y = r.y0; y < r.y1 && !r.empty(); ++y)
    std::copy_n(in + size_t(y - r.y0) * r.w() * 4, size_t(r.w()) * 4, out.pixel(r.x0, y));
}

size_t piece_floats(const Piece& piece) { return (piece.is_rect ? piece.rect.pixels() : piece.range.count) * 4; }

// Whether `out` is already a width x height image (one kept from an earlier frame).
bool has_size(const Image& out, int width, int height) {
  return out.width == width && out.height == height && out.rgba.size() == size_t(width) * size_t(height) * 4;
}

// `out` as a width x height image of zeros: reshaped when its size differs, else cleared
// in place, so that an image kept from frame to frame costs no fresh pages (a fresh
// 16 MB image costs its page faults and a zero fill every frame).
void clear_image(Image& out, int width, int height) {
  if (has_size(out, width, height))
    std::fill(out.rgba.begin(), out.rgba.end(), 0.0f);
  else
    out = Image(width, height);
}

// Sends this rank's finished pieces to the root, which assembles the image in `out`
// (zero where no layer reaches); `out` is left alone elsewhere.
// The indices of the non-empty finished pieces held by the ranks whose place relative
// to the root, (rank - root) mod n, lies in [lo, hi), in order.
std::vector<size_t> pieces_of(const Group& g, const std::vector<Piece>& pieces, int lo, int hi) {
  std::vector<size_t> out;
  for (size_t i = 0; i < pieces.size(); ++i) {
    const int v = (pieces[i].rank - g.root + g.n) % g.n;
    if (v >= lo && v < hi && piece_floats(pieces[i]) > 0) out.push_back(i);
  }
  return out;
}

// The gather beyond kAllToAllHeadersUpTo ranks: the pieces climb a binomial tree to the
// root, each rank sending what its subtree holds to its parent in one message, so the
// root takes ceil(log2 n) messages instead of n - 1 one after another (each a round trip
// before its data when large: in the simulation the gather was 18.6 of pass 3's 18.8 ms at
// 256 nodes on 25 GbE). A piece held at relative place v travels popcount(v) hops.
void tree_gather(Group& g, const std::vector<Piece>& pieces, Image& out) {
  const int n = g.n, v = (g.rank - g.root + n) % n;
  std::vector<std::vector<float>> held(pieces.size());
  for (size_t i : pieces_of(g, pieces, v, v + 1)) {
    held[i].resize(piece_floats(pieces[i]));
    if (pieces[i].is_rect) g.backend.read_rect(pieces[i].rect, held[i].data());
    else g.backend.read(pieces[i].range.begin, pieces[i].range.count, held[i].data());
  }
  for (int d = 1; d < n; d *= 2) {
    g.steps += 1;
    if (v % (2 * d) == d) {  // this subtree's pieces go up, and this rank is done
      const std::vector<size_t> up = pieces_of(g, pieces, v, std::min(v + d, n));
      size_t floats = 0;
      for (size_t i : up) floats += held[i].size();
      if (floats > 0)
        g.send_floats((g.root + v - d) % n, kTagGather, floats, [&](float* o) {
          for (size_t i : up) o = std::copy(held[i].begin(), held[i].end(), o);
        });
    } else if (v % (2 * d) == 0 && v + d < n) {
      const std::vector<size_t> below = pieces_of(g, pieces, v + d, std::min(v + 2 * d, n));
      size_t floats = 0;
      for (size_t i : below) floats += piece_floats(pieces[i]);
      const float* in = g.recv_floats((g.root + v + d) % n, kTagGather, floats);
      for (size_t i : below) {
        held[i].assign(in, in + piece_floats(pieces[i]));
        in += piece_floats(pieces[i]);
      }
    }
  }
  if (g.rank != g.root) return;
  clear_image(out, g.width, g.height);
  for (size_t i = 0; i < pieces.size(); ++i)
    if (!held[i].empty()) place(out, pieces[i], held[i].data());
}

void gather(Group& g, const std::vector<Piece>& pieces, Image& out) {
  if (g.n > kAllToAllHeadersUpTo) return tree_gather(g, pieces, out);
  if (g.n > 1) g.steps += 1;
  if (g.rank != g.root) {
    for (const Piece& piece : pieces)
      if (piece.rank != g.rank) continue;
      else if (piece.is_rect) g.send_rect(g.root, kTagGather, piece.rect);
      else g.send_range(g.root, kTagGather, piece.range);
    return;
  }
  clear_image(out, g.width, g.height);
  for (const Piece& piece : pieces) {
    if (piece.rank == g.root && !piece.is_rect) {
      g.backend.read(piece.range.begin, piece.range.count, out.rgba.data() + piece.range.begin * 4);
    } else if (piece.rank == g.root && !piece.rect.empty()) {  // straight into the image
      g.backend.read_rect(piece.rect, out.pixel(piece.rect.x0, piece.rect.y0), size_t(g.width) * 4);
    } else if (const float* in = g.recv_floats(piece.rank, kTagGather, piece_floats(piece), piece.is_rect)) {
      place(out, piece, in);
    }
  }
}

// Starts the image with the front-most layer: its pixels in `rect` (row pitch `pitch`
// floats), zero elsewhere. Front to back from zero, the first "over" would give the
// same pixels; copying them and clearing only around them saves a pass over the image.
void start_image(Image& out, int width, int height, const PixelRect& rect, const float* in, size_t pitch) {
  const bool kept = has_size(out, width, height);
  if (!kept) out = Image(width, height);
  const size_t row = size_t(width) * 4;
  for (int y = 0; y < height; ++y) {
    float* line = out.rgba.data() + size_t(y) * row;
    if (y < rect.y0 || y >= rect.y1) {
      if (kept) std::fill_n(line, row, 0.0f);
      continue;
    }
    if (kept) std::fill_n(line, size_t(rect.x0) * 4, 0.0f);
    std::copy_n(in + size_t(y - rect.y0) * pitch, size_t(rect.w()) * 4, line + size_t(rect.x0) * 4);
    if (kept) std::fill(line + size_t(rect.x1) * 4, line + row, 0.0f);
  }
}

// The root strategy's exchange on the root: every other rank's layer and the group its
// headers describe. Whatever fails here is sent to every other rank as the verdict (one
// byte 0 when all is well), so a bad argument fails on every rank alike.
Group collect_layers(Group& own, const Header& mine, std::vector<size_t>& sizes) {
  const std::vector<int> others = ranks_but(own.n, own.rank);
  std::string verdict;
  std::vector<Header> all(own.n);
  all[own.rank] = mine;
  std::unique_ptr<Group> g;
  try {
    sizes = recv_pieces(own, kTagRoot, others, all);
    g = std::make_unique<Group>(check_headers(own.comm, own.backend, all, own.root));
  } catch (const Error& e) {
    verdict = e.what();
  }
  const std::string message = verdict.empty() ? std::string(1, '\0') : verdict;
  for (int r : others) own.comm.send(r, kTagRootVerdict, message.data(), message.size());
  if (!verdict.empty()) throw Error(verdict);
  g->wire = own.wire;
  return *g;
}

// The root strategy (compositing.h). Every other rank sends its layer's valid rectangle,
// header in front, and waits for the root's verdict on the headers; the root composes
// the layers front to back straight into `out` (out = out OVER L_p, p = 0..n-1), on the
// host whatever the backend: the pieces arrive on the host, and a device would only add
// an upload and a read-back. Returns the number of exchange rounds.
int root_compose(Group& own, const Header& mine, const HostLayer& layer, Image& out) {
  if (own.rank != own.root) {
    send_piece(own, own.root, kTagRoot, &mine, layer, layer.part(whole_image(own.width, own.height)));
    const std::vector<uint8_t> verdict = own.comm.recv(own.root, kTagRootVerdict);
    if (!(verdict.size() == 1 && verdict[0] == 0)) throw Error(std::string(verdict.begin(), verdict.end()));
    return own.n > 1 ? 1 : 0;
  }
  std::vector<size_t> sizes;
  Group g = collect_layers(own, mine, sizes);
  bool started = false;
  for (int p = 0; p < g.n; ++p) {
    const int r = g.rank_at[p];
    const PixelRect& rect = g.rect_at[p];
    if (rect.empty()) continue;
    const bool own_layer = r == g.rank;
    const float* in = own_layer ? layer.row_of(rect.y0, rect.x0) : piece_pixels(g, r, kTagRoot, sizes, rect);
    const size_t pitch = own_layer ? layer.pitch : size_t(rect.w()) * 4;
    if (!started) {
      start_image(out, g.width, g.height, rect, in, pitch);
      started = true;
      continue;
    }
    for (int y = rect.y0; y < rect.y1; ++y)
      compose_pixels(out.pixel(rect.x0, y), in + size_t(y - rect.y0) * pitch, size_t(rect.w()), false);
  }
  if (!started) clear_image(out, g.width, g.height);  // nothing visible
  return g.n > 1 ? 1 : 0;
}

// The default clock of CompositeStats.
double steady_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The clock the statistics are taken with (CompositeStats::clock_ms, for the simulator).
using ClockMs = double (*)();
ClockMs stats_clock(const CompositeStats* stats) { return stats && stats->clock_ms ? stats->clock_ms : steady_ms; }

void record(CompositeStats* stats, const Communicator& comm, uint64_t bytes_before, double start, double gather_start,
            int steps) {
  if (!stats) return;
  const double end = stats_clock(stats)();
  stats->bytes_sent = comm.bytes_sent() - bytes_before;
  stats->ms = end - start;
  stats->gather_ms = end - gather_start;
  stats->steps = steps;
}

// The gather and the statistics.
void finish(Group& g, const std::vector<Piece>& pieces, double start, uint64_t bytes_before, CompositeStats* stats,
            Image& out) {
  const double gather_start = stats_clock(stats)();
  gather(g, pieces, out);
  record(stats, g.comm, bytes_before, start, gather_start, g.steps);
}

}  // namespace

void composite_rect_into(Image& out, Communicator& comm, int width, int height, const PixelRect& valid,
                         const float* rows, size_t pitch, int order, CompositeStrategy chosen, int root,
                         ComposeBackend& backend, CompositeStats* stats, WireFormat wire) {
  const double start = stats_clock(stats)();
  const CompositeStrategy strategy = resolve_strategy(chosen, comm.size());
  const uint64_t bytes_before = comm.bytes_sent();
  if (width < 0 || height < 0)  // before any message: only this rank can know
    throw Error("composite: " + comm.peer_name(comm.rank()) + ": layer of " + std::to_string(width) + "x" +
                std::to_string(height));
  const Header mine = make_header(order, width, height, valid);
  if (strategy == CompositeStrategy::Root) {
    Group own = unchecked_group(comm, backend, mine, root, wire);
    const int steps = root_compose(own, mine, host_layer(mine, rows, pitch), out);
    return record(stats, comm, bytes_before, start, start, steps);  // its one exchange is the gather
  }
  if (strategy == CompositeStrategy::DirectSend) {
    Group g = direct_send(comm, backend, mine, rows, pitch, root, wire);
    return finish(g, direct_send_pieces(g), start, bytes_before, stats, out);
  }
  Group g = check_headers(comm, backend, share_headers(comm, mine), root);
  g.wire = wire;
  backend.load_layer(rows, pitch, width, height, g.rect_at[order]);
  std::vector<Piece> pieces;
  switch (strategy) {
    case CompositeStrategy::ParallelPipeline: pieces = parallel_pipeline(g); break;
    case CompositeStrategy::BinarySwap: pieces = binary_swap(g); break;
    case CompositeStrategy::DirectSend:
    case CompositeStrategy::Root:
    case CompositeStrategy::Auto: break;
  }
  finish(g, pieces, start, bytes_before, stats, out);
}

Image composite_rect(Communicator& comm, int width, int height, const PixelRect& valid, const float* rows,
                     size_t pitch, int order, CompositeStrategy strategy, int root, ComposeBackend& backend,
                     CompositeStats* stats, WireFormat wire) {
  Image out;
  composite_rect_into(out, comm, width, height, valid, rows, pitch, order, strategy, root, backend, stats, wire);
  return out;
}

Image composite(Communicator& comm, const Image& layer, int order, CompositeStrategy strategy,
                int root, ComposeBackend& backend, CompositeStats* stats, WireFormat wire,
                const PixelRect* valid) {
  Image out;
  composite_into(out, comm, layer, order, strategy, root, backend, stats, wire, valid);
  return out;
}

void composite_into(Image& out, Communicator& comm, const Image& layer, int order, CompositeStrategy strategy,
                    int root, ComposeBackend& backend, CompositeStats* stats, WireFormat wire,
                    const PixelRect* valid) {
  if (layer.width < 0 || layer.height < 0 || layer.rgba.size() != size_t(layer.width) * layer.height * 4)
    throw Error("composite: " + comm.peer_name(comm.rank()) + ": layer of " + std::to_string(layer.width) +
                "x" + std::to_string(layer.height) + " holds " + std::to_string(layer.rgba.size()) + " floats");
  const PixelRect v = valid ? *valid : whole_image(layer.width, layer.height);
  // A rectangle outside the layer fails in the header check, on every rank alike.
  const bool inside = !v.empty() && v.x0 >= 0 && v.y0 >= 0 && v.x1 <= layer.width && v.y1 <= layer.height;
  const float* rows = inside ? layer.rgba.data() + (size_t(v.y0) * layer.width + v.x0) * 4 : layer.rgba.data();
  composite_rect_into(out, comm, layer.width, layer.height, v, rows, size_t(layer.width) * 4, order, strategy, root,
                      backend, stats, wire);
}

}  // namespace dtvr
