#pragma once
// Depth-camera (Kinect-like) simulation: renders a SurfelMap through a pinhole camera into a
// z-buffer and turns the valid pixels into a point cloud with depth noise.
//
// Frames. The camera pose given to capture() is map -> optical frame, the optical frame being
// z forward, x right, y down (REP 103 "_optical" frames, what depth drivers publish clouds in).
// opticalFromLink() is the fixed rotation from camera_link (x forward, y left, z up).
//
// Model.
//  * Pinhole, pixel (u, v) centre at column u, row v; the image edges are at the field of view:
//    fx = (width / 2) / tan(hfov / 2), fy = (height / 2) / tan(vfov / 2), principal point at
//    the image centre ((width - 1) / 2, (height - 1) / 2). 57 x 43 deg at 640 x 480 give
//    fx = 589.4, fy = 609.6 (the real Kinect's are about 580 both; its 57 x 43 is rounded).
//  * Every surfel is splatted: the pixels of its projected bounding box are intersected with
//    the disc's plane along their rays and kept when the hit lies within the radius, so depth
//    is exact on the disc (a plane renders as a plane, not as steps at the surfel centres). A
//    z-buffer keeps the nearest hit: occlusion. Surfels are two-sided (map normals need not be
//    consistently oriented).
//  * Valid pixels: true depth z in [min_range, max_range] (Kinect: 0.8 - 4 m). Nearer surfaces
//    still occlude (they give invalid pixels, as a Kinect gives no depth too close), down to
//    near_clip; surfels reaching closer than near_clip are not rendered at all.
//  * Noise: the depth is z + sigma(z) n with sigma(z) = noise_k z^2 (Khoshelham & Elberink 2012;
//    Kinect: k ~ 0.0012 - 0.0028 / m), n standard normal, applied along the pixel's ray. The
//    validity test uses the true depth, so the set of valid pixels does not depend on the seed.
//  * The cloud holds the valid pixels in row-major pixel order.
//
// Once warm (buffers sized by the first frame), capture() does not allocate.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/core/pose.hpp"
#include "drl/sim/random.hpp"
#include "drl/sim/surfel_map.hpp"

namespace drl::sim {

struct DepthCameraModel {
  int width = 640;
  int height = 480;
  double hfov = radians(57.0);  // rad
  double vfov = radians(43.0);  // rad
  float min_range = 0.8f;       // m, on depth (z), as depth cameras gate
  float max_range = 4.0f;       // m
  float noise_k = 0.0019f;      // 1/m: sigma(z) = noise_k * z^2
  float near_clip = 0.05f;      // m

  /// Microsoft Kinect v1 / Asus Xtion: 640 x 480, 57 x 43 deg, 0.8 - 4 m, 30 Hz.
  static DepthCameraModel kinect() { return DepthCameraModel{}; }

  double fx() const { return 0.5 * width / std::tan(0.5 * hfov); }
  double fy() const { return 0.5 * height / std::tan(0.5 * vfov); }
  double cx() const { return 0.5 * (width - 1); }
  double cy() const { return 0.5 * (height - 1); }

  void validate() const {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
      throw Error("depth camera: image size must be in 1 .. 16384 pixels");
    }
    if (!(hfov > 0.0 && hfov < std::numbers::pi) || !(vfov > 0.0 && vfov < std::numbers::pi)) {
      throw Error("depth camera: fields of view must be in (0, 180) deg");
    }
    if (!(near_clip > 0.0f) || !(min_range >= near_clip) || !(max_range > min_range) ||
        !std::isfinite(max_range)) {
      throw Error("depth camera: need 0 < near_clip <= min_range < max_range (finite)");
    }
    if (!(noise_k >= 0.0f) || !std::isfinite(noise_k)) {
      throw Error("depth camera: noise_k must be >= 0");
    }
  }
};

/// Rotation taking optical-frame coordinates (z forward, x right, y down) to camera_link
/// coordinates (x forward, y left, z up): camera_link -> optical as a transform.
inline Pose3 opticalFromLink() {
  Pose3 p = Pose3::Identity();
  p.linear() << 0, 0, 1,  //
      -1, 0, 0,           //
      0, -1, 0;
  return p;
}

class DepthCamera {
 public:
  explicit DepthCamera(const DepthCameraModel& model = DepthCameraModel::kinect()) : model_(model) {
    model_.validate();
    const auto n = static_cast<std::size_t>(model_.width) * static_cast<std::size_t>(model_.height);
    zbuf_.resize(n);
    measured_.resize(n);
    ray_x_.resize(static_cast<std::size_t>(model_.width));
    ray_y_.resize(static_cast<std::size_t>(model_.height));
    for (int u = 0; u < model_.width; ++u) {
      ray_x_[static_cast<std::size_t>(u)] = static_cast<float>((u - model_.cx()) / model_.fx());
    }
    for (int v = 0; v < model_.height; ++v) {
      ray_y_[static_cast<std::size_t>(v)] = static_cast<float>((v - model_.cy()) / model_.fy());
    }
  }

  const DepthCameraModel& model() const { return model_; }

  /// Renders `map` seen from `map_T_optical` and writes the valid pixels, with noise drawn
  /// from `rng`, into `out` (optical frame; no normals, no intensities). Returns the count.
  std::size_t capture(const SurfelMap& map, const Pose3& map_T_optical, std::mt19937_64& rng,
                      PointCloud& out) {
    render(map, map_T_optical);
    return toCloud(rng, out);
  }

  /// Fills the z-buffer only (true depth; +inf where no surfel was hit).
  void render(const SurfelMap& map, const Pose3& map_T_optical) {
    std::fill(zbuf_.begin(), zbuf_.end(), std::numeric_limits<float>::infinity());
    const Eigen::Matrix3f r = map_T_optical.linear().transpose().cast<float>();
    const Eigen::Vector3f t =
        (-(map_T_optical.linear().transpose() * map_T_optical.translation())).cast<float>();
    const auto fx = static_cast<float>(model_.fx()), fy = static_cast<float>(model_.fy());
    const auto cx = static_cast<float>(model_.cx()), cy = static_cast<float>(model_.cy());
    const float near = model_.near_clip, far = model_.max_range;
    const int w = model_.width, h = model_.height;
    for (std::size_t i = 0; i < map.centers.size(); ++i) {
      const float rad = map.radii[i];
      const Eigen::Vector3f c = r * map.centers[i] + t;
      if (c.z() - rad < near || c.z() - rad > far) continue;
      const Eigen::Vector3f n = r * map.normals[i];
      // Exact axis-aligned bounds of the disc: along axis k it reaches r * sqrt(1 - n_k^2).
      const Eigen::Vector3f e =
          rad * (Eigen::Vector3f::Ones() - n.cwiseAbs2()).cwiseMax(0.0f).cwiseSqrt();
      const float zlo = c.z() - e.z(), zhi = c.z() + e.z();
      // Extremes of x / z and y / z over that box (all of it in front of the camera).
      const float xlo = c.x() - e.x(), xhi = c.x() + e.x();
      const float ylo = c.y() - e.y(), yhi = c.y() + e.y();
      const float ulo = fx * (xlo / (xlo < 0.0f ? zlo : zhi)) + cx;
      const float uhi = fx * (xhi / (xhi > 0.0f ? zlo : zhi)) + cx;
      const float vlo = fy * (ylo / (ylo < 0.0f ? zlo : zhi)) + cy;
      const float vhi = fy * (yhi / (yhi > 0.0f ? zlo : zhi)) + cy;
      if (uhi < 0.0f || vhi < 0.0f || ulo > static_cast<float>(w - 1) ||
          vlo > static_cast<float>(h - 1)) {
        continue;
      }
      const int u0 = std::max(0, static_cast<int>(std::ceil(ulo)));
      const int u1 = std::min(w - 1, static_cast<int>(std::floor(uhi)));
      const int v0 = std::max(0, static_cast<int>(std::ceil(vlo)));
      const int v1 = std::min(h - 1, static_cast<int>(std::floor(vhi)));
      const float nc = n.dot(c);
      const float r2 = rad * rad;
      for (int v = v0; v <= v1; ++v) {
        const float dy = ray_y_[static_cast<std::size_t>(v)];
        const float base = n.y() * dy + n.z();
        float* row = zbuf_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(w);
        for (int u = u0; u <= u1; ++u) {
          const float dx = ray_x_[static_cast<std::size_t>(u)];
          const float denom = n.x() * dx + base;
          if (std::abs(denom) < 1e-6f) continue;  // ray in the disc's plane
          const float z = nc / denom;             // the ray is (dx, dy, 1) z
          if (!(z > near) || z >= row[u]) continue;
          const float ex = z * dx - c.x(), ey = z * dy - c.y(), ez = z - c.z();
          if (ex * ex + ey * ey + ez * ez <= r2) row[u] = z;
        }
      }
    }
  }

  /// Converts the z-buffer into the noisy cloud; also fills measuredDepth().
  std::size_t toCloud(std::mt19937_64& rng, PointCloud& out) {
    out.clear();
    const int w = model_.width, h = model_.height;
    bool have_spare = false;
    double spare = 0.0;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const std::size_t k =
            static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
        const float z = zbuf_[k];
        if (!(z >= model_.min_range && z <= model_.max_range)) {
          measured_[k] = 0.0f;
          continue;
        }
        // Box-Muller pairs: both values are used, halving the cost of the noise on 200 000
        // pixels; the sequence is still a pure function of the engine's output.
        double g;
        if (have_spare) {
          g = spare;
          have_spare = false;
        } else {
          const double u1 = uniformOpen01(rng), u2 = uniformOpen01(rng);
          const double m = std::sqrt(-2.0 * std::log(u1));
          g = m * std::cos(2.0 * std::numbers::pi * u2);
          spare = m * std::sin(2.0 * std::numbers::pi * u2);
          have_spare = true;
        }
        const float zn = z + model_.noise_k * z * z * static_cast<float>(g);
        measured_[k] = zn;
        out.points.emplace_back(zn * ray_x_[static_cast<std::size_t>(u)],
                                zn * ray_y_[static_cast<std::size_t>(v)], zn);
      }
    }
    return out.points.size();
  }

  /// True depth of the last render (row-major, +inf where nothing was hit).
  const std::vector<float>& trueDepth() const { return zbuf_; }
  /// Measured depth of the last toCloud (0 for invalid pixels, as depth images encode it).
  const std::vector<float>& measuredDepth() const { return measured_; }

 private:
  DepthCameraModel model_;
  std::vector<float> zbuf_, measured_;
  std::vector<float> ray_x_, ray_y_;
};

}  // namespace drl::sim
