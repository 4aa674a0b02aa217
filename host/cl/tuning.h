// Per-device launch tuning of the slice kernels: pixels per work-item (the vector width VW
// of kernels/slice.cl, 1 = a scalar work-item) and the work-group shape in pixels.
// `dtvr-micro tune` measures the best setting of a device and stores it in a JSON file
// keyed by device name and driver version; the renderer reads it when the user gave no
// setting, and otherwise falls back to what measured fastest on PoCL: 16 lanes and
// 16 x 8 work-groups on CPU devices, one lane elsewhere (source: ../shared/POCL.md).
//
// File (path: $DTVR_TUNING_FILE, else $XDG_CACHE_HOME/dtvr/tuning.json, else
// ~/.cache/dtvr/tuning.json):
//   {"devices": {"<name> | <driver>": {"vector_width": 16, "local_x": 16, "local_y": 8}}}
// A missing file or a device not in it gives the defaults. A file that exists but is
// malformed is an error (dtvr::Error naming the file and what is wrong): the file is
// written only by `dtvr-micro tune`, so a broken one means a hand edit gone wrong, and
// silently rendering with other settings would hide it. Delete the file to reset.
#pragma once
#include <optional>
#include <string>

#include "host/cl/cl_runtime.h"

namespace dtvr {

struct KernelTuning {
  int vector_width = 1;  // 1, 4, 8 or 16 pixels (texels) per work-item
  int local_x = 16;      // work-group width in pixels (work-items: local_x / vector_width)
  int local_y = 8;       // work-group height in rows
  bool operator==(const KernelTuning& o) const {
    return vector_width == o.vector_width && local_x == o.local_x && local_y == o.local_y;
  }
};

// The settings used without a tuning entry: 16 lanes on CPU devices (PoCL vectorizes
// only explicit vectors), 1 elsewhere (GPUs want one pixel per work-item); 16x8 pixels.
KernelTuning default_tuning(const std::string& device_type);
// "<name> | <driver>": a driver update may change what is fastest, so it keys the entry.
std::string tuning_key(const DeviceInfo& device);
// Where the tuning file lives (see above).
std::string tuning_file_path();
// Throws dtvr::Error when the setting is out of range ("<where>: vector_width must be ...").
void check_tuning(const KernelTuning& t, const std::string& where);

// The entry for `key` in the file at `path`: nullopt when the file or the entry does not
// exist; throws dtvr::Error when the file is malformed.
std::optional<KernelTuning> read_tuning(const std::string& path, const std::string& key);
// Adds or replaces the entry for `key`, keeping the others; writes atomically.
void store_tuning(const std::string& path, const std::string& key, const KernelTuning& t);

// What the renderer uses for `device`: its entry in tuning_file_path(), else the default.
KernelTuning tuning_for(const DeviceInfo& device);

}  // namespace dtvr
