#include "host/slicing/skip_grid.h"

#include <algorithm>
#include <functional>
#include <limits>

namespace dtvr {

SkipGrid::SkipGrid(const Volume& volume, const Brick& brick, const TransferFunction& tf, int table_size)
    : SkipGrid(volume, volume.read_box(brick.buf_origin, brick.buf_dims), tf, table_size) {}

SkipGrid::SkipGrid(const Volume& volume, const VoxelBox& buffer, const TransferFunction& tf, int table_size)
    : volume_(volume), tf_(tf), table_size_(table_size) {
  compute_ranges(buffer);
  update_visible();
}

void SkipGrid::set_transfer_function(const TransferFunction& tf, int table_size) {
  tf_ = tf;
  table_size_ = table_size;
  update_visible();
}

void SkipGrid::set_margin(double margin) {
  if (margin == margin_) return;
  margin_ = margin;
  update_visible();
}

void SkipGrid::retile(const Brick& brick) {
  compute_ranges(volume_.read_box(brick.buf_origin, brick.buf_dims));
  update_visible();
}

namespace {

// Folds of min and max from "nothing yet": a float fold starts at +-inf and skips NaN
// (std::min(lo, NaN) keeps lo), an integer fold starts at the type's extremes.
template <class T>
struct Fold {
  T lo = std::numeric_limits<T>::has_infinity ? std::numeric_limits<T>::infinity() : std::numeric_limits<T>::max();
  T hi = std::numeric_limits<T>::has_infinity ? -std::numeric_limits<T>::infinity() : std::numeric_limits<T>::lowest();
  void add(T v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void add(const Fold& f) {
    lo = std::min(lo, f.lo);
    hi = std::max(hi, f.hi);
  }
};

// Voxels [8c - 1, 8c + 8] of an axis of n (clamped): what cell c's samples can read.
int cell_first(int c) { return std::max(c * SkipGrid::kCell - 1, 0); }
int cell_last(int c, int n) { return std::min(c * SkipGrid::kCell + SkipGrid::kCell, n - 1); }

// Each cell's value range, separably: first every row's range over each cell's x
// window, then every cell's over its rows, so each voxel is read about 1.25 times in
// a contiguous loop (not 1.95 times, ten at a time). Integer types fold in their own
// type (exact, and float(min) = min of the floats); floats skip NaN as before.
template <class T>
void cell_ranges(const VoxelBox& box, const glm::ivec3& cells, const std::function<size_t(const glm::ivec3&)>& id,
                 std::vector<float>& min_out, std::vector<float>& max_out) {
  const glm::ivec3 n = box.dims;
  const size_t rows = size_t(n.y) * n.z;
  std::vector<Fold<T>> row_ranges(rows * size_t(cells.x));
  for (size_t r = 0; r < rows; ++r) {
    const size_t first = r * size_t(n.x);
    for (int cx = 0; cx < cells.x; ++cx) {
      Fold<T>& f = row_ranges[r * size_t(cells.x) + size_t(cx)];
      for (int i = cell_first(cx), last = cell_last(cx, n.x); i <= last; ++i)
        f.add(voxel_at<T>(box.bytes.data(), first + size_t(i)));
    }
  }
  for (int cz = 0; cz < cells.z; ++cz)
    for (int cy = 0; cy < cells.y; ++cy)
      for (int cx = 0; cx < cells.x; ++cx) {
        Fold<T> f;
        for (int k = cell_first(cz), kl = cell_last(cz, n.z); k <= kl; ++k)
          for (int j = cell_first(cy), jl = cell_last(cy, n.y); j <= jl; ++j)
            f.add(row_ranges[(size_t(k) * n.y + size_t(j)) * size_t(cells.x) + size_t(cx)]);
        const size_t c = id({cx, cy, cz});
        min_out[c] = float(f.lo);
        max_out[c] = float(f.hi);
      }
}

}  // namespace

void SkipGrid::compute_ranges(const VoxelBox& box) {
  const glm::ivec3 n = box.dims;
  origin_ = box.lo;
  cells_ = (n + kCell - 1) / kCell;
  const size_t count = size_t(cells_.x) * cells_.y * cells_.z;
  min_.assign(count, 0.f);
  max_.assign(count, 0.f);
  with_voxel_type(box.type, [&](auto type) {
    cell_ranges<decltype(type)>(box, cells_, [this](const glm::ivec3& c) { return id(c); }, min_, max_);
  });
}

bool SkipGrid::cell_visible(size_t id) const {
  if (!(min_[id] <= max_[id])) return true;  // no number to judge by
  return tf_.max_table_opacity(volume_.to_tf_coordinate(min_[id]), volume_.to_tf_coordinate(max_[id]),
                               table_size_) > 0.0;
}

// In voxel-centre coordinates u, a sample reads voxels floor(u) and floor(u) + 1, so the
// cell of buffer voxels [8c, 8c + 8) covers u in [8c - 1, 8c + 7) (the first and last
// cells reach out to everything clamped onto them).
// Back to world coordinates: p = (u + 0.5) * s - n * s / 2 (SPEC §1).
Box SkipGrid::cell_box(const glm::ivec3& c) const {
  auto to_world = [&](int a, double u) {
    const double s = volume_.spacing[a], half = volume_.dims[a] * s / 2;
    return u <= -1e299 ? -1e300 : u >= 1e299 ? 1e300 : (u + 0.5) * s - half;
  };
  Box cell;
  for (int a = 0; a < 3; ++a) {
    const double lo = c[a] == 0 ? -1e300 : origin_[a] + c[a] * kCell - 1.0;
    const double hi = c[a] == cells_[a] - 1 ? 1e300 : origin_[a] + c[a] * kCell + kCell - 1.0;
    cell.lo[a] = to_world(a, lo) - margin_;
    cell.hi[a] = to_world(a, hi) + margin_;
  }
  return cell;
}

void SkipGrid::update_visible() {
  visible_cells_.clear();
  visible_ = Box{glm::dvec3(1e300), glm::dvec3(-1e300)};
  for (int cz = 0; cz < cells_.z; ++cz)
    for (int cy = 0; cy < cells_.y; ++cy)
      for (int cx = 0; cx < cells_.x; ++cx) {
        const glm::ivec3 c(cx, cy, cz);
        if (!cell_visible(id(c))) continue;
        const Box cell = cell_box(c);
        visible_.lo = glm::min(visible_.lo, cell.lo);
        visible_.hi = glm::max(visible_.hi, cell.hi);
        visible_cells_.push_back(cell);
      }
}

}  // namespace dtvr
