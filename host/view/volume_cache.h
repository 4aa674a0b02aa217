// The volumes `dtvr view` has loaded, by the scene file's "volume" block: a patch that
// leaves the volume alone reuses it, and the server's validation and the frame loop
// share one copy. The two most recent volumes are kept (the current one and the one a
// pending patch may be replacing), so that memory stays bounded while the user switches.
#pragma once
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "host/core/scene.h"
#include "host/core/volume.h"

namespace dtvr {

// Bins of the viewer's histogram.
constexpr int kHistogramBins = 256;

class VolumeCache {
 public:
  // The volume `desc` names; `key` identifies it (the scene file's "volume" block,
  // serialised). Loads it on first use; throws dtvr::Error as load_volume does.
  std::shared_ptr<const Volume> get(const std::string& key, const VolumeDesc& desc);
  // Keeps a volume loaded elsewhere (the command line's) under `key`, with its histogram
  // when that was counted elsewhere too (by every rank, each over its slabs).
  void put(const std::string& key, std::shared_ptr<const Volume> volume, std::vector<uint64_t> histogram = {});
  // Voxel counts over kHistogramBins bins of the TF coordinate (the viewer's histogram),
  // cached; counted here (rank 0 alone) unless put() was given them.
  std::vector<uint64_t> histogram(const std::string& key, const VolumeDesc& desc);

 private:
  struct Entry {
    std::string key;
    std::shared_ptr<const Volume> volume;
    std::vector<uint64_t> histogram;
  };
  Entry& entry(const std::string& key, const VolumeDesc& desc);

  std::mutex mutex_;
  std::vector<Entry> entries_;  // most recent first
};

}  // namespace dtvr
