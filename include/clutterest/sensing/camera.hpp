#pragma once
// Pinhole camera (OpenCV convention: x right, y down, z forward along the optical axis) and
// depth image -> world cloud.

#include <cstdint>
#include <vector>

#include "clutterest/core/image.hpp"
#include "clutterest/core/types.hpp"

namespace clutterest {

struct CameraIntrinsics {
  int width = 640;
  int height = 640;
  float fx = 600.0f;
  float fy = 600.0f;
  float cx = 319.5f;
  float cy = 319.5f;
};

struct Camera {
  CameraIntrinsics intrinsics;
  Pose camera_to_world = Pose::Identity();

  /// The default top-down camera: 1.0 m above the table centre, looking straight down,
  /// image x along world x, image y along world -y. 640 x 640 pixels, ~1.07 m field at the table.
  static Camera top_down(float height = 1.0f) {
    Camera c;
    Pose p = Pose::Identity();
    Mat3 r;
    r << 1, 0, 0,  //
        0, -1, 0,  //
        0, 0, -1;
    p.linear() = r;
    p.translation() = Vec3(0.0f, 0.0f, height);
    c.camera_to_world = p;
    return c;
  }

  /// Throws clutterest::Error on impossible intrinsics.
  void validate() const {
    const auto& k = intrinsics;
    CLUTTEREST_CHECK(k.width > 0 && k.height > 0, "camera image size must be positive");
    CLUTTEREST_CHECK(k.fx > 0 && k.fy > 0 && std::isfinite(k.fx) && std::isfinite(k.fy),
                     "camera focal lengths must be positive and finite");
    CLUTTEREST_CHECK(std::isfinite(k.cx) && std::isfinite(k.cy), "camera principal point must be finite");
    CLUTTEREST_CHECK(camera_to_world.matrix().allFinite(), "camera pose must be finite");
  }

  /// Camera-frame point of pixel (u, v) at depth d (pixel centres at integer coordinates).
  Vec3 unproject(float u, float v, float depth) const {
    const auto& k = intrinsics;
    return Vec3((u - k.cx) / k.fx * depth, (v - k.cy) / k.fy * depth, depth);
  }

  /// Pixel coordinates (u, v) and depth of a camera-frame point.
  Vec3 project(const Vec3& p_camera) const {
    const auto& k = intrinsics;
    return Vec3(k.fx * p_camera.x() / p_camera.z() + k.cx, k.fy * p_camera.y() / p_camera.z() + k.cy, p_camera.z());
  }
};

/// World-frame points of all pixels with depth > 0 and, when `mask` is given, mask == instance.
inline Cloud depth_to_cloud(const DepthImage& depth, const Camera& camera, const InstanceMask* mask = nullptr,
                            std::uint16_t instance = 0) {
  camera.validate();
  CLUTTEREST_CHECK(depth.width == camera.intrinsics.width && depth.height == camera.intrinsics.height,
                   "depth image size " + std::to_string(depth.width) + " x " + std::to_string(depth.height) +
                       " does not match the camera's " + std::to_string(camera.intrinsics.width) + " x " +
                       std::to_string(camera.intrinsics.height));
  if (mask) {
    CLUTTEREST_CHECK(mask->width == depth.width && mask->height == depth.height,
                     "instance mask size does not match the depth image");
  }
  std::vector<Vec3> pts;
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const float d = depth(u, v);
      if (!(d > 0.0f) || !std::isfinite(d)) continue;
      if (mask && (*mask)(u, v) != instance) continue;
      pts.push_back(camera.camera_to_world * camera.unproject(static_cast<float>(u), static_cast<float>(v), d));
    }
  }
  Cloud out(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = pts[i];
  return out;
}

}  // namespace clutterest
