#include "host/slicing/frame_setup.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "host/slicing/segment_length.h"

namespace dtvr {

static void put(float* dst, const glm::dvec3& v) {
  dst[0] = float(v.x);
  dst[1] = float(v.y);
  dst[2] = float(v.z);
}

FrameSetup make_frame_setup(const Scene& scene, const Volume& volume) {
  FrameSetup f;
  f.scene = &scene;
  const int w = scene.image.width, h = scene.image.height;
  f.camera = make_camera_basis(scene.camera, w, h);
  const glm::dvec3 half = volume.extent() * 0.5;
  f.volume_box = Box{-half, half};
  const SliceOrientation orientation =
      scene.light.scattering.spreads() ? SliceOrientation::AlongLight : SliceOrientation::HalfAngle;
  f.slices = make_slice_setup(f.camera.forward, scene.light.direction, f.volume_box,
                              scene.quality.slice_spacing, orientation);
  f.light = make_light_grid(f.slices.light_dir, f.volume_box, scene.quality.light_resolution);
  f.light_margin = 2.0 * std::max(f.light.du, f.light.dv) * 1.01;

  FrameParams& P = f.params;
  put(P.eye, scene.camera.eye);
  put(P.fwd, f.camera.forward);
  put(P.right, f.camera.right);
  put(P.up, f.camera.up);
  P.perspective = f.camera.perspective;
  if (f.camera.perspective) {
    P.tan_x = float(f.camera.tan_half_fov * f.camera.aspect);
    P.tan_y = float(f.camera.tan_half_fov);
  } else {
    P.tan_x = float(f.camera.aspect * scene.camera.height / 2);
    P.tan_y = float(scene.camera.height / 2);
  }
  P.image_w = w;
  P.image_h = h;
  put(P.slice_normal, f.slices.normal);
  P.slice_spacing = float(f.slices.spacing);
  put(P.light_dir, f.slices.light_dir);
  set_light_grid(P, f.light);
  put(P.light_color, scene.light.color);
  P.ambient = float(scene.light.ambient);
  P.light_step = float(f.slices.light_step());
  P.light_half_step = scene.quality.light_midpoint ? 0.5f * P.light_step : 0.0f;
  for (int a = 0; a < 3; ++a) {
    P.to_voxel_scale[a] = float(1.0 / volume.spacing[a]);
    P.to_voxel_offset[a] = float(volume.dims[a] * 0.5 - 0.5);
    P.vol_dims[a] = volume.dims[a];
  }
  P.value_lo = float(volume.range_lo);
  // hi == lo: a huge scale sends every value above lo to 1 and lo itself to 0 (SPEC §1).
  P.value_scale = volume.range_hi > volume.range_lo
                      ? float(1.0 / (volume.range_hi - volume.range_lo))
                      : std::numeric_limits<float>::max();
  P.tf_size = scene.quality.tf_table_size;
  P.eye_termination = scene.quality.early_termination ? kEyeTermination : 2.0f;
  P.light_termination = scene.quality.early_termination ? kLightTermination : -1.0f;
  // Pre-integration's sub-samples light themselves along the whole eye segment back to
  // the previous plane (kernels/slice.cl sub_sampled_segment): a brick's light region
  // reaches one segment further, so that no brick of a split falls back to the plain
  // segment where the single brick sub-samples.
  if (scene.quality.sub_sampled()) f.light_margin += segment_reach(f);
  return f;
}

void set_light_grid(FrameParams& P, const LightGrid& g) {
  for (int a = 0; a < 3; ++a) {
    P.light_u[a] = float(g.u[a]);
    P.light_v[a] = float(g.v[a]);
  }
  P.light_u0 = float(g.u0);
  P.light_v0 = float(g.v0);
  P.light_du = float(g.du);
  P.light_dv = float(g.dv);
  P.light_res_u = g.res_u;
  P.light_res_v = g.res_v;
}

FrameParams brick_frame_params(const FrameSetup& f, const Brick& b, const Rect& fr, const Rect& lr,
                               int tf_size) {
  FrameParams P = f.params;
  P.frame_x0 = fr.x0;
  P.frame_y0 = fr.y0;
  P.frame_w = fr.w;
  P.frame_h = fr.h;
  P.lrect_x0 = lr.x0;
  P.lrect_y0 = lr.y0;
  P.lrect_w = lr.w;
  P.lrect_h = lr.h;
  for (int a = 0; a < 3; ++a) {
    P.brick_lo[a] = P.light_lo[a] = float(b.box.lo[a]);
    P.brick_hi[a] = P.light_hi[a] = float(b.box.hi[a]);
    P.hi_inclusive[a] = b.hi_inclusive[a];
    P.buf_origin[a] = b.buf_origin[a];
    P.buf_dims[a] = b.buf_dims[a];
  }
  P.tf_size = tf_size;
  return P;
}

Box brick_light_box(const Brick& brick, const FrameSetup& f) {
  if (brick.box == f.volume_box) return brick.box;
  if (f.light_from_volume_start) return upstream_light_box(brick, f);
  return grow_box(brick.box, f.light_margin, f.volume_box);
}

Rect brick_light_rect(const Brick& brick, const FrameSetup& f) {
  return light_rect(f.light, box_corners(brick_light_box(brick, f)));
}

Box upstream_light_box(const Brick& brick, const FrameSetup& f) {
  int first, last;
  slice_range(f.slices, brick.box, first, last);
  if (first > last) return Box{glm::dvec3(1), glm::dvec3(-1)};  // no plane meets it
  // Planes are processed by increasing position along the normal: the region is the
  // volume's part at or below the last plane, bounded by its corners there and its cut.
  const double limit = f.slices.position(last);
  std::vector<glm::dvec3> points = slice_polygon(f.slices.normal, limit, f.volume_box);
  for (const glm::dvec3& c : box_corners(f.volume_box))
    if (glm::dot(f.slices.normal, c) <= limit) points.push_back(c);
  Box region{glm::dvec3(1e300), glm::dvec3(-1e300)};
  for (const glm::dvec3& p : points) {
    region.lo = glm::min(region.lo, p);
    region.hi = glm::max(region.hi, p);
  }
  // The light midpoint rule and the rounding of the cut: one margin more, in the volume.
  return grow_box(intersect_boxes(region, f.volume_box), f.light_margin, f.volume_box);
}

}  // namespace dtvr
