#include "host/view/volume_cache.h"

#include <algorithm>

#include "host/core/histogram.h"
#include "host/io/volume_io.h"

namespace dtvr {

namespace {
constexpr size_t kVolumesKept = 2;
}  // namespace

VolumeCache::Entry& VolumeCache::entry(const std::string& key, const VolumeDesc& desc) {
  auto it = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; });
  if (it == entries_.end()) {
    Entry fresh{key, std::make_shared<const Volume>(load_volume(desc)), {}};
    entries_.insert(entries_.begin(), std::move(fresh));
    if (entries_.size() > kVolumesKept) entries_.pop_back();
    return entries_.front();
  }
  std::rotate(entries_.begin(), it, it + 1);  // most recent first
  return entries_.front();
}

std::shared_ptr<const Volume> VolumeCache::get(const std::string& key, const VolumeDesc& desc) {
  std::lock_guard<std::mutex> lock(mutex_);
  return entry(key, desc).volume;
}

void VolumeCache::put(const std::string& key, std::shared_ptr<const Volume> volume, std::vector<uint64_t> histogram) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; }),
                 entries_.end());
  entries_.insert(entries_.begin(), Entry{key, std::move(volume), std::move(histogram)});
  if (entries_.size() > kVolumesKept) entries_.pop_back();
}

std::vector<uint64_t> VolumeCache::histogram(const std::string& key, const VolumeDesc& desc) {
  std::lock_guard<std::mutex> lock(mutex_);
  Entry& e = entry(key, desc);
  if (e.histogram.empty()) e.histogram = tf_histogram(*e.volume, kHistogramBins);
  return e.histogram;
}

}  // namespace dtvr
