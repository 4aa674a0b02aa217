// IceT's side of the compositing benchmark (composite_icet.h). The identity matrices and
// the [-1, 1]^3 bounds make the layer cover the whole tile, so IceT's own culling keeps
// every rank in; `valid` is the rendered viewport IceT skips the rest by (as ParaView
// passes it).
#include "bench/composite_icet.h"

#include <mpi.h>

#include <IceT.h>
#include <IceTMPI.h>

#include <algorithm>

#include "host/core/error.h"

namespace dtvr::bench {

std::vector<IcetStrategy> icet_strategies() {
  const std::vector<std::pair<std::string, IceTEnum>> singles = {
      {"bswap", ICET_SINGLE_IMAGE_STRATEGY_BSWAP},
      {"radixk", ICET_SINGLE_IMAGE_STRATEGY_RADIXK},
      {"tree", ICET_SINGLE_IMAGE_STRATEGY_TREE}};
  std::vector<IcetStrategy> out;
  for (const auto& [name, single] : singles) {
    out.push_back({"icet/reduce/" + name, int(ICET_STRATEGY_REDUCE), int(single)});
    out.push_back({"icet/sequential/" + name, int(ICET_STRATEGY_SEQUENTIAL), int(single)});
  }
  out.push_back({"icet/direct", int(ICET_STRATEGY_DIRECT), int(ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC)});
  return out;
}

struct IcetCompositor::State {
  IceTContext context;
  int width, height;
  IceTImage last = icetImageNull();
};

namespace {
void check_icet(const char* what) {
  const IceTEnum e = icetGetError();
  if (e != ICET_NO_ERROR) throw Error(std::string("IceT: ") + what + " failed (error 0x" + std::to_string(e) + ")");
}
}  // namespace

IcetCompositor::IcetCompositor(int width, int height, const std::vector<int>& rank_at)
    : state_(std::make_unique<State>()) {
  IceTCommunicator comm = icetCreateMPICommunicator(MPI_COMM_WORLD);
  state_->context = icetCreateContext(comm);
  icetDestroyMPICommunicator(comm);  // the context keeps its own duplicate
  state_->width = width;
  state_->height = height;
  icetDiagnostics(ICET_DIAG_ERRORS | ICET_DIAG_ALL_NODES);
  icetResetTiles();
  icetAddTile(0, 0, width, height, 0);
  icetPhysicalRenderSize(width, height);
  icetSetColorFormat(ICET_IMAGE_COLOR_RGBA_FLOAT);
  icetSetDepthFormat(ICET_IMAGE_DEPTH_NONE);
  icetCompositeMode(ICET_COMPOSITE_MODE_BLEND);
  icetDisable(ICET_CORRECT_COLORED_BACKGROUND);
  icetEnable(ICET_ORDERED_COMPOSITE);
  const std::vector<IceTInt> order(rank_at.begin(), rank_at.end());
  icetCompositeOrder(order.data());
  icetBoundingBoxd(-1, 1, -1, 1, -1, 1);
  check_icet("set-up");
}

IcetCompositor::~IcetCompositor() { icetDestroyContext(state_->context); }

void IcetCompositor::composite(const IcetStrategy& s, const Image& layer, const PixelRect& valid) {
  icetSetContext(state_->context);
  icetStrategy(IceTEnum(s.strategy));
  icetSingleImageStrategy(IceTEnum(s.single_image_strategy));
  const IceTDouble identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const IceTFloat background[4] = {0, 0, 0, 0};
  const IceTInt viewport[4] = {valid.x0, valid.y0, std::max(0, valid.x1 - valid.x0), std::max(0, valid.y1 - valid.y0)};
  state_->last = icetCompositeImage(layer.rgba.data(), nullptr, viewport, identity, identity, background);
  check_icet(s.name.c_str());
}

Image IcetCompositor::last_image() const {
  const IceTImage& result = state_->last;
  if (icetImageIsNull(result) || icetImageGetNumPixels(result) != IceTSizeType(state_->width) * state_->height)
    return Image();
  Image out(state_->width, state_->height);
  const IceTFloat* color = icetImageGetColorcf(result);
  std::copy(color, color + out.rgba.size(), out.rgba.begin());
  return out;
}

}  // namespace dtvr::bench
