// The shadow-map message of pass 1 (distributed_renderer.h): a brick's transmittance
// plane over a rectangle of the light grid and, with translucency, its scattered light,
// on the wire format of comm/wire_format.h. A message from another rank is input: a
// malformed one is a dtvr::Error, never a read past its end.
#pragma once
#include <cstdint>
#include <vector>

#include "comm/wire_format.h"
#include "host/slicing/pass_results.h"
#include "host/slicing/slice_geometry.h"

namespace dtvr {

// Serialisation of a transmittance plane (rect + values; 1 is "empty" for the sparse
// formats) and, with translucency, its scattered light, for the shadow-map messages.
std::vector<uint8_t> pack_plane(const Plane& plane, const Rect& part, WireFormat format);
// The plane of a message for a receiver whose light grid is `grid` ({0, 0, res_u,
// res_v}): the message's rectangle must lie inside it, which also bounds what is
// allocated before the values are decoded. Throws dtvr::Error on a malformed message.
Plane unpack_plane(const std::vector<uint8_t>& bytes, WireFormat format, const Rect& grid,
                   bool scattering = false);

}  // namespace dtvr
