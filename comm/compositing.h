// Ordered sort-last compositing (the paper's pass 3, §4-§5): every rank holds a full-size
// premultiplied RGBA layer of its part of the volume; the layers are composed front to
// back with "over" in visibility order and the result lands on one root rank. As in
// IceT, every strategy has the same signature and one function selects among them.
//
// Strategies (n ranks, S = one full image in bytes, s_k = strip k's bytes):
//  - ParallelPipeline, the paper's Listing 1 [LRN96]: the ring is the visibility order.
//    The image is cut into n row strips; in n-1 steps each position sends one strip to
//    the next and composes the one it receives from the previous with its own copy.
//    Strip k starts at position k, visits k+1..n-1 and wraps to 0..k-1. "Over" is not
//    commutative, so after the wrap the message carries two accumulators: back
//    (positions k..n-1, each new position composed under it) and front (positions 0..,
//    in order); the last position composes front OVER back. Position (k-1) mod n ends
//    with strip k and sends it to the root. Bytes (partition.h, pipeline_bytes):
//    (n-1) s_0 + sum_{k>=1} (n+k-2) s_k in the ring, about (n-1)(1.5 n - 1)/n S over
//    the group: per rank still bounded independently of n, as the paper says, but
//    1.5 S instead of the S of an unordered ring, the price of the second accumulator.
//  - DirectSend: rank k owns strip k; everyone sends it strip k of its layer and it
//    composes all n in order: (n-1) S in all. Its pieces carry the header (below), so
//    it needs no header round: one exchange and the gather.
//  - BinarySwap [MPHK94]: log2 n rounds between partners in visibility order, each
//    keeping half of their common pixel range and composing the partner's half in
//    order; n not a power of two first folds pairs of order neighbours (partition.h).
//    With m = 2^floor(log2 n): (m-1) S in the rounds plus one full layer per fold.
//  - Root (IceT's DIRECT strategy with one tile): every rank sends its whole layer to the
//    root, which composes all n front to back straight into the image, on the host: one
//    exchange and no gather, (n-1) S in all, all of it into one rank. It trades the
//    other strategies' parallel blending for fewer rounds, which pays on one node and
//    at few ranks, where a round costs more than a blend. The root answers each rank
//    with a one-byte verdict on the headers (below) instead of a header round.
// The first three then gather the finished pieces on the root, after a 28-byte header from every
// rank to every other that checks the orders form a permutation and the sizes agree, and
// tells every rank where every layer can be non-empty (its valid rectangle). From those
// rectangles every rank knows which part of each piece any layer reaches, so a message
// holds only that part (none at all when it is empty), the receiver composes only that
// part, and the backend loads only the valid rectangle: since A OVER 0 = A and
// 0 OVER B = B exactly, the image is the same bit for bit as with whole-image layers,
// and the bytes above are what whole-image rectangles send.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "comm/communicator.h"
#include "comm/compose_backend.h"
#include "host/core/image.h"
#include "comm/wire_format.h"

namespace dtvr {

// Auto is not a strategy of its own: each composite() picks one by the group's size
// (resolve_strategy), so every rank of a group picks the same.
enum class CompositeStrategy { ParallelPipeline, DirectSend, BinarySwap, Root, Auto };

// "pipeline", "direct", "binary-swap", "root", "auto". parse throws dtvr::Error listing
// the names. all_composite_strategies() lists the four concrete ones.
const char* composite_strategy_name(CompositeStrategy s);
CompositeStrategy parse_composite_strategy(const std::string& name);
const std::vector<CompositeStrategy>& all_composite_strategies();

// The strategy `s` stands for in a group of n: itself, or for Auto root up to 6, then
// binary swap where n is a power of two and direct send where it is not. Where those come
// from (docs/performance.md, docs/simulation.md): root was the fastest measured at 2-4
// ranks on one node (ahead of IceT) and simulated at 2-6 nodes (network only); from 8
// nodes binary swap simulated the fastest at powers of two (8-1024) and direct send at the
// others (12-96), where binary swap first folds pairs.
CompositeStrategy resolve_strategy(CompositeStrategy s, int n);

struct CompositeStats {
  uint64_t bytes_sent = 0;  // by this rank during the call, every message counted
  double ms = 0;            // wall time of the call on this rank
  double gather_ms = 0;     // of which the gather of the finished pieces on the root
  int steps = 0;            // communication rounds after the header, gather included
  // Where ms and gather_ms come from, in milliseconds: null is the steady clock. The
  // simulator (bench/sim) passes the simulated clock, which the steady clock is not.
  double (*clock_ms)() = nullptr;
};

// Called by every rank of `comm` with its layer (same size everywhere; zeros where the
// rank has nothing) and its position `order` in the front-to-back visibility order (a
// permutation of 0..n-1 over the ranks). Returns the composite on `root`, an empty Image
// elsewhere. Throws dtvr::Error on bad arguments (on every rank alike) or when a peer
// fails (within the communicator's timeout). `stats` may be null. Pieces travel in
// `wire` format (wire_format.h): Dense sends exactly the bytes above; Sparse only
// the non-empty pixels, plus a 16-byte header and 8 bytes per run a message. `valid`,
// when given, is the rectangle outside which `layer` is zero (a framelet's rectangle);
// null means the whole layer.
Image composite(Communicator& comm, const Image& layer, int order, CompositeStrategy strategy,
                int root, ComposeBackend& backend, CompositeStats* stats = nullptr,
                WireFormat wire = WireFormat::Dense, const PixelRect* valid = nullptr);

// The same for a layer given by the pixels of its valid rectangle only: `rows` is the
// rectangle's top left pixel, `pitch` floats from one of its rows to the next. For a
// framelet, which then needs no full-size layer.
Image composite_rect(Communicator& comm, int width, int height, const PixelRect& valid, const float* rows,
                     size_t pitch, int order, CompositeStrategy strategy, int root, ComposeBackend& backend,
                     CompositeStats* stats = nullptr, WireFormat wire = WireFormat::Dense);

// The same two into `out` on the root, reshaped when its size differs and every pixel
// written, so that an image kept from frame to frame costs no fresh pages; `out` is left
// alone on the other ranks.
void composite_into(Image& out, Communicator& comm, const Image& layer, int order, CompositeStrategy strategy,
                    int root, ComposeBackend& backend, CompositeStats* stats = nullptr,
                    WireFormat wire = WireFormat::Dense, const PixelRect* valid = nullptr);
void composite_rect_into(Image& out, Communicator& comm, int width, int height, const PixelRect& valid,
                         const float* rows, size_t pitch, int order, CompositeStrategy strategy, int root,
                         ComposeBackend& backend, CompositeStats* stats = nullptr,
                         WireFormat wire = WireFormat::Dense);

}  // namespace dtvr
