// Writes the seed corpus of fuzz_wire (corpus/fuzz_wire/) from real messages: shadow
// maps made by pack_plane and framelet pieces made by encode_values, in every format,
// each prefixed with fuzz_wire.cpp's selector byte. Usage: make_wire_seeds FOLDER
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "comm/wire_format.h"
#include "host/slicing/shadow_message.h"

namespace {

void write_seed(const std::string& path, uint8_t selector, const std::vector<uint8_t>& prefix,
                const std::vector<uint8_t>& message) {
  std::ofstream out(path, std::ios::binary);
  out.put(char(selector));
  out.write(reinterpret_cast<const char*>(prefix.data()), std::streamsize(prefix.size()));
  out.write(reinterpret_cast<const char*>(message.data()), std::streamsize(message.size()));
}

// A 6x4 map at (20, 10) of the light grid: opaque in one corner, empty elsewhere.
dtvr::Plane sample_plane(bool scattering) {
  dtvr::Plane p;
  p.rect = {20, 10, 6, 4};
  p.values.assign(24, 1.0f);
  for (int i : {0, 1, 6, 7}) p.values[size_t(i)] = 0.25f;
  for (auto& g : p.generated)
    if (scattering) g.assign(24, 0.0f), g[0] = 0.5f;
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string dir = argv[1];
  const char* names[3] = {"dense", "sparse", "sparse16"};
  for (uint8_t f = 0; f < 3; ++f) {
    const auto format = dtvr::WireFormat(f);
    for (bool scattering : {false, true}) {
      const dtvr::Plane p = sample_plane(scattering);
      write_seed(dir + "/shadow_" + names[f] + (scattering ? "_scattering" : ""), uint8_t(f | 4 | (scattering ? 8 : 0)),
                 {}, dtvr::pack_plane(p, p.rect, format));
    }
    // A framelet piece of 5 RGBA pixels, two of them empty.
    const std::vector<float> piece = {0, 0, 0, 0, 0.5f, 0.2f, 0.1f, 0.6f, 0, 0, 0, 0, 1, 1, 1, 1, 0.1f, 0, 0, 0.1f};
    write_seed(dir + "/piece_" + names[f], f, {5, 0, 3}, dtvr::encode_values(piece.data(), 5, 4, 0.0f, format));
  }
  return 0;
}
