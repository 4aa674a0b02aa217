// Where the per-pixel work of compositing happens. A strategy (compositing.h) moves
// pieces of images between ranks; the backend holds this rank's layer and composes each
// received piece into it, so the strategies are written once for the CPU and for
// OpenCL device memory (the paper: each step is a kernel on device memory).
//
// All pixels are interleaved premultiplied RGBA floats; offsets and counts are in
// pixels of the full-size layer (partition.h's PixelRange).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "comm/partition.h"

namespace dtvr {

// Premultiplied "over" in place, for i < n:
//   incoming_in_front: layer[i] = incoming[i] OVER layer[i]
//   otherwise:         layer[i] = layer[i] OVER incoming[i]
// with A OVER B = A + (1 - A.alpha) * B on all four channels. The host version of
// kernels/composite.cl's compose_into.
void compose_pixels(float* layer, const float* incoming, size_t n, bool incoming_in_front);

class ComposeBackend {
 public:
  virtual ~ComposeBackend() = default;
  virtual std::string name() const = 0;
  // Takes a copy of this rank's full layer (`pixels` RGBA pixels); resets earlier state.
  virtual void load_layer(const float* rgba, size_t pixels) = 0;
  // compose_pixels() on the layer's pixels [offset, offset + n) with `incoming`.
  virtual void compose(size_t offset, const float* incoming, size_t n, bool incoming_in_front) = 0;
  // Copies the layer's pixels [offset, offset + n) into `out` (n * 4 floats).
  virtual void read(size_t offset, size_t n, float* out) = 0;

  std::vector<float> read(size_t offset, size_t n) {
    std::vector<float> out(n * 4);
    read(offset, n, out.data());
    return out;
  }

  // The same for a layer `width` x `height` that is zero outside `valid`, given by the
  // pixels of `valid` only: `rows` is its top left pixel, `pitch` floats from one of its
  // rows to the next (width * 4 inside a whole layer, valid.w() * 4 packed). And for
  // rectangles of the layer, their pixels packed row after row (rect.pixels() * 4).
  // These defaults go through the calls above; a backend overrides them to touch only
  // the rectangles (the CPU one) or to use rectangle transfers (the OpenCL one).
  virtual void load_layer(const float* rows, size_t pitch, int width, int height, const PixelRect& valid);
  virtual void compose_rect(const PixelRect& rect, const float* incoming, bool incoming_in_front);
  // `pitch`: floats from one row of `out` to the next (0: packed, rect.w() * 4).
  virtual void read_rect(const PixelRect& rect, float* out, size_t pitch = 0);

  // Memory the strategies reuse from frame to frame (a backend lives as long as its
  // brick): receive buffers, one per peer, and decoded floats. Fresh multi-MB buffers
  // every frame cost page faults that outweigh the copies themselves.
  struct Scratch {
    std::vector<std::vector<uint8_t>> messages;
    std::vector<float> floats;
  };
  Scratch& scratch() { return scratch_; }

 private:
  Scratch scratch_;

 protected:
  int width_ = 0;  // of the layer, for the rectangle calls
};

class CpuComposeBackend : public ComposeBackend {
 public:
  std::string name() const override { return "cpu"; }
  void load_layer(const float* rgba, size_t pixels) override;
  void compose(size_t offset, const float* incoming, size_t n, bool incoming_in_front) override;
  void read(size_t offset, size_t n, float* out) override;
  using ComposeBackend::read;
  // Copies only `valid`, after clearing what the previous frames wrote (`dirty_`): the
  // cost follows the framelets, not the image.
  void load_layer(const float* rows, size_t pitch, int width, int height, const PixelRect& valid) override;
  void compose_rect(const PixelRect& rect, const float* incoming, bool incoming_in_front) override;
  void read_rect(const PixelRect& rect, float* out, size_t pitch = 0) override;

 private:
  std::vector<float> layer_;
  PixelRect dirty_;         // outside it the layer is zero (when rect_loaded_)
  bool rect_loaded_ = false;
};

}  // namespace dtvr
