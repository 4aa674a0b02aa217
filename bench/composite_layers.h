// The layers of the compositing benchmark (bench/composite_bench.cpp): what each rank
// holds when pass 3 starts, as a volume cut into bricks leaves it. The volume covers the
// middle `coverage` of the image on both axes; it is cut into one brick per rank along x,
// and each brick's framelet is its slab's columns grown by `overlap` slab widths on each
// side (neighbouring bricks' footprints overlap under perspective and rotation). Inside
// its rectangle a framelet holds premultiplied RGBA with 10% empty pixels (the corners a
// box's projection leaves), zero outside. Everything is a function of (layout, rank), so
// the root rebuilds every layer for the serial reference without any communication.
#pragma once
#include <cstdint>
#include <vector>

#include "comm/partition.h"
#include "host/core/image.h"

namespace dtvr::bench {

struct CompositeLayout {
  int width = 512, height = 512, ranks = 2;
  double coverage = 0.8;  // of each image axis, by the whole volume
  double overlap = 0.25;  // of a slab width, on each side of each framelet
};

// Rank `rank`'s non-empty rectangle.
PixelRect layer_rect(const CompositeLayout& layout, int rank);

// Rank `rank`'s full-size layer (zero outside layer_rect).
Image make_layer(const CompositeLayout& layout, int rank);

// Every rank's visibility position: a fixed shuffle, the same on all ranks, so that the
// ring of ranks and the visibility order differ (as they do for most views).
std::vector<int> visibility_positions(int ranks);

// The serial front-to-back composite of every rank's layer (compose_pixels, in order).
Image reference_composite(const CompositeLayout& layout);

}  // namespace dtvr::bench
