// Partition arithmetic of the compositing strategies, kept apart from any communication
// so that it is unit-tested without MPI or threads (as IceT tests its partitions).
//
// Pixels are addressed by their index in the row-major image (y * width + x); every
// piece a strategy moves is one contiguous PixelRange of that index.
#pragma once
#include <cstddef>
#include <cstdint>

namespace dtvr {

struct RowRange {
  int begin = 0, end = 0;  // rows [begin, end)
  int count() const { return end - begin; }
};

struct PixelRange {
  size_t begin = 0, count = 0;  // pixels [begin, begin + count)
  size_t end() const { return begin + count; }
};

// A rectangle of the image: columns [x0, x1), rows [y0, y1). What a rank's layer can be
// non-empty in (its framelet's rectangle): the strategies send only the part of a piece
// that some rectangle reaches, since "over" with zero pixels changes nothing, exactly.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  int w() const { return empty() ? 0 : x1 - x0; }
  int h() const { return empty() ? 0 : y1 - y0; }
  size_t pixels() const { return size_t(w()) * size_t(h()); }
};
PixelRect whole_image(int width, int height);
PixelRect intersect(const PixelRect& a, const PixelRect& b);  // empty when they miss
PixelRect bounding(const PixelRect& a, const PixelRect& b);   // an empty one adds nothing

// Strip k of n over an image of `height` rows: rows [k*H/n, (k+1)*H/n) (Listing 1 of
// the paper). Strips tile the image in order; with n > H some strips are empty.
RowRange strip_rows(int height, int n, int k);
PixelRange strip_pixels(int width, int height, int n, int k);
PixelRect strip_rect(int width, int height, int n, int k);
// The part of `r` within rows [rows.y0, rows.y1) of `rows` (a contiguous range again).
PixelRange clip_to_rows(PixelRange r, int width, const PixelRect& rows);

// Binary swap. Its exchanges need a power-of-two group: the first fold_count(n) pairs of
// visibility-order neighbours (positions 2i, 2i+1) first combine into position 2i, the
// odd one dropping out; the 2^floor(log2 n) remaining positions take part in the swap as
// "virtual positions" 0..m-1 in the same visibility order.
int largest_power_of_two_at_most(int n);  // n >= 1
int fold_count(int n);                    // n - largest_power_of_two_at_most(n)
// The virtual position of visibility position `pos`, or -1 for a rank folded away.
int swap_virtual_position(int pos, int n);
// The visibility position of virtual position `v` (inverse of the above).
int swap_position(int v, int n);
// The pixels virtual position v of m (a power of two) holds after the swap rounds of
// `rounds` bits (0 .. log2 m): in round r partners differ in bit r of v; the one with
// bit r clear lies in front and keeps the lower half of their common range.
PixelRange swap_region(size_t pixels, int m, int v, int rounds);
// The two halves a pair splits its common range into: lower gets count/2 pixels.
PixelRange lower_half(PixelRange r);
PixelRange upper_half(PixelRange r);

// Groups up to this size share headers all to all and gather flat; larger ones use an
// allgather and a tree (compositing.cpp says why; the byte counts below follow it).
constexpr int kAllToAllHeadersUpTo = 16;

// Bytes the whole group sends during a composite(), summed over ranks, counting every
// message (see compositing.h for what each strategy sends):
//   header:    28 bytes from each rank to each other one: 28 n (n-1) (all to all up to
//              16 ranks; beyond, Bruck's allgather: the same bytes in ceil(log2 n) rounds);
//   pipeline:  strip k (s_k = its pixels * 16 bytes) makes n-1 hops round the ring,
//              one accumulator before the wrap, two (front and back) after it:
//              k = 0: (n-1) s_k;  k >= 1: (n-k) s_k + (k-1) 2 s_k = (n+k-2) s_k;
//              then the finished strip k goes from position (k-1) mod n to the root
//              unless that position is the root's.
//   direct send: (n-1) s_k for every strip, then the same gather (strip k finishes
//              on rank k, so the root keeps strip `root_rank`).
//   Beyond 16 ranks the gather climbs a binomial tree: a finished strip held at place v
//   relative to the root (v = (rank - root) mod n) travels popcount(v) hops; only
//   direct_send_bytes counts that (pipeline_bytes holds up to 16 ranks).
//   root:      every other rank's whole layer with its 28-byte header, and a one-byte
//              verdict back to each: (n-1) (28 + S + 1).
// These hold for layers that may be non-empty anywhere (a whole-image rectangle); with
// smaller rectangles every piece shrinks to what the rectangles reach.
uint64_t header_bytes(int n);
uint64_t pipeline_bytes(int width, int height, int n, int root_position);
uint64_t direct_send_bytes(int width, int height, int n, int root_rank);
uint64_t root_bytes(int width, int height, int n);

// Visibility position that holds finished strip k after the pipeline's n-1 steps.
int pipeline_final_position(int k, int n);

}  // namespace dtvr
