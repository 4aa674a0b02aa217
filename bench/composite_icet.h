// IceT beside dtvr in the compositing benchmark: ordered BLEND compositing of
// pre-rendered float RGBA layers with icetCompositeImage, one tile covering the image,
// displayed on rank 0. Built only when CMake finds IceT (Debian's paraview-dev ships it
// as vtkIceTCore / vtkIceTMPI); DTVR_HAVE_ICET says whether it was.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "bench/composite_layers.h"
#include "host/core/image.h"

namespace dtvr::bench {

struct IcetStrategy {
  std::string name;  // e.g. "icet/reduce/bswap"
  int strategy, single_image_strategy;  // IceTEnum values
};

// The (multi-tile, single-image) strategy pairs that support ordered compositing; with
// one tile the multi-tile strategies hand the image to the single-image one (REDUCE,
// SEQUENTIAL) or composite it themselves (DIRECT).
std::vector<IcetStrategy> icet_strategies();

class IcetCompositor {
 public:
  // Every rank alike, after MPI_Init; `rank_at[p]` is the rank at visibility position p.
  IcetCompositor(int width, int height, const std::vector<int>& rank_at);
  ~IcetCompositor();
  IcetCompositor(const IcetCompositor&) = delete;
  IcetCompositor& operator=(const IcetCompositor&) = delete;

  // Composites `layer` (non-empty inside `valid` only). Throws dtvr::Error when IceT
  // reports an error.
  void composite(const IcetStrategy& s, const Image& layer, const PixelRect& valid);
  // The last composite on rank 0 (copied out of IceT's buffer), empty elsewhere.
  Image last_image() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace dtvr::bench
