#pragma once
// Top-down maps over the workspace (the paper's Sec. III-C; docs/method.md step 5):
//  - HeightMap: the observed height map (highest observed point per pixel) and the observed
//    instance map (which object the camera saw there);
//  - UncertaintyMap: fused per-point uncertainties projected top-down (per object and pixel the mean
//    of the points there by default, PixelRule::max for the highest; over objects, the highest),
//    raised where the camera did not see the object, with per-object footprints and means.
//
// Pixel convention (MapGrid): u (column) grows along +x, v (row) grows along -y, so a PNG of the
// map looks like the default top-down camera's image. Pixel (u, v) covers
// x in [x_min + u * res, x_min + (u + 1) * res), y in (y_max - (v + 1) * res, y_max - v * res].
// Defaults: 500 x 500 pixels of 2 mm over x, y in [-0.5, 0.5] m.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/core/image.hpp"
#include "clutterest/core/parallel.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/estimate/estimate.hpp"
#include "clutterest/sensing/observation.hpp"
#include "clutterest/sensing/camera.hpp"

namespace clutterest {

/// The map's pixel grid over the workspace.
struct MapGrid {
  int width = 500;            ///< pixels along +x
  int height = 500;           ///< pixels along -y
  float resolution = 0.002f;  ///< metres per pixel
  float x_min = -0.5f;        ///< world x of the left edge
  float y_max = 0.5f;         ///< world y of the top edge

  float x_max() const { return x_min + static_cast<float>(width) * resolution; }
  float y_min() const { return y_max - static_cast<float>(height) * resolution; }
  int size() const { return width * height; }

  void validate() const {
    CLUTTEREST_CHECK(width > 0 && height > 0,
                     "map grid size must be positive, got " + std::to_string(width) + " x " + std::to_string(height));
    CLUTTEREST_CHECK(resolution > 0.0f && std::isfinite(resolution),
                     "map grid resolution must be positive and finite, got " + std::to_string(resolution));
    CLUTTEREST_CHECK(std::isfinite(x_min) && std::isfinite(y_max), "map grid origin must be finite");
  }

  /// True when (x, y) lies on the grid.
  bool contains(float x, float y) const {
    int u = 0, v = 0;
    return pixel(x, y, u, v);
  }
  /// Pixel of (x, y); false (and u, v untouched) when it is off the grid. Computed in double
  /// with a 1e-4 pixel nudge so that decimal boundaries (x = 0 with 2 mm pixels) land where
  /// they read, despite 0.002f not being exact.
  bool pixel(float x, float y, int& u, int& v) const {
    if (!std::isfinite(x) || !std::isfinite(y)) return false;
    const double res = resolution;
    const double fu = std::floor((static_cast<double>(x) - x_min) / res + 1e-4);
    const double fv = std::floor((static_cast<double>(y_max) - y) / res + 1e-4);
    if (fu < 0.0 || fv < 0.0 || fu >= width || fv >= height) return false;
    u = static_cast<int>(fu);
    v = static_cast<int>(fv);
    return true;
  }
  /// World x-y of the centre of pixel (u, v).
  Vec2 centre(int u, int v) const {
    return Vec2(x_min + (static_cast<float>(u) + 0.5f) * resolution,
                y_max - (static_cast<float>(v) + 0.5f) * resolution);
  }
  /// World x-y of the centre of the pixel with linear index v * width + u.
  Vec2 centre(int index) const { return centre(index % width, index / width); }
};

/// The observed height map and instance map.
struct HeightMap {
  MapGrid grid;
  Image<float> height;            ///< metres above the table; NaN where no point was observed
  Image<std::uint16_t> instance;  ///< 0 = table / unknown, k = estimates[k - 1] (highest point's object)

  bool observed(int u, int v) const { return !std::isnan(height(u, v)); }
};

/// One object's part of the uncertainty map: the pixels its completed shape projects to.
struct ObjectFootprint {
  std::vector<int> pixels;         ///< linear indices v * width + u, ascending
  std::vector<float> uncertainty;  ///< per pixel: the fused values there combined (PixelRule), raised where unseen
  std::vector<std::uint8_t> seen;  ///< per pixel: 1 when the camera saw this object there
  float mean = 1.0f;               ///< mean over the pixels; 1 (unknown) when the footprint is empty
  float max = 1.0f;
  float min = 1.0f;
  int argmax = -1;  ///< linear pixel index of the maximum (first in scan order on ties)
  int argmin = -1;  ///< linear pixel index of the minimum (first in scan order on ties)

  bool empty() const { return pixels.empty(); }
};

/// How the values of the points that land on one map pixel are combined (MapBuilder::Settings).
enum class PixelRule : std::uint8_t { max, mean };

/// The uncertainty map: per pixel, the highest uncertainty of any object there.
struct UncertaintyMap {
  MapGrid grid;
  Image<float> uncertainty;              ///< 0 where no object projects
  Image<std::uint16_t> owner;            ///< 0 = none, k = estimates[k - 1] (the object of the maximum)
  std::vector<ObjectFootprint> objects;  ///< one per estimate, same order

  /// Per-object mean uncertainty (the quantity of Eq. (8) and of the stop rule).
  std::vector<float> object_means() const {
    std::vector<float> m;
    m.reserve(objects.size());
    for (const auto& o : objects) m.push_back(o.mean);
    return m;
  }
};

/// The observed instance map shows `label` within `tolerance` pixels of (u0, v0) (the unseen-pixel
/// rule's test; MapBuilder::Settings::seen_tolerance).
inline bool seen_near(const Image<std::uint16_t>& instance, int u0, int v0, std::uint16_t label, int tolerance) {
  if (tolerance == 0) return instance(u0, v0) == label;
  for (int v = std::max(0, v0 - tolerance); v <= std::min(instance.height - 1, v0 + tolerance); ++v)
    for (int u = std::max(0, u0 - tolerance); u <= std::min(instance.width - 1, u0 + tolerance); ++u)
      if (instance(u, v) == label) return true;
  return false;
}

/// The pixels that (2r+1)^2 squares around some centre pixels cover, as a box clipped to the grid;
/// its cells are numbered row by row.
struct SplatBox {
  int u_lo = 0, v_lo = 0, width = 0, height = 0;  ///< width 0: empty

  /// The box of the squares of radius r around `centres` (elements with members u and v).
  template <class Centres>
  static SplatBox around(const Centres& centres, int r, const MapGrid& g) {
    SplatBox b;
    if (centres.empty()) return b;
    int u_lo = g.width, u_hi = -1, v_lo = g.height, v_hi = -1;
    for (const auto& c : centres) {
      u_lo = std::min(u_lo, c.u), u_hi = std::max(u_hi, c.u);
      v_lo = std::min(v_lo, c.v), v_hi = std::max(v_hi, c.v);
    }
    b.u_lo = std::max(0, u_lo - r), b.v_lo = std::max(0, v_lo - r);
    b.width = std::min(g.width - 1, u_hi + r) - b.u_lo + 1;
    b.height = std::min(g.height - 1, v_hi + r) - b.v_lo + 1;
    return b;
  }
  std::size_t cells() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
  bool contains(int u, int v) const { return u >= u_lo && v >= v_lo && u < u_lo + width && v < v_lo + height; }
  /// The cell of pixel (u, v), which the box contains.
  std::size_t at(int u, int v) const {
    return static_cast<std::size_t>(v - v_lo) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u - u_lo);
  }
  /// f(cell) for every cell of the square of radius r around (u0, v0) inside the box, row by row.
  template <class F>
  void square(int u0, int v0, int r, F&& f) const {
    for (int v = std::max(v_lo, v0 - r); v <= std::min(v_lo + height - 1, v0 + r); ++v)
      for (int u = std::max(u_lo, u0 - r); u <= std::min(u_lo + width - 1, u0 + r); ++u) f(at(u, v));
  }
};

/// One object's points splatted onto the map grid, each as a (2r+1)^2 square, in a box around
/// them (not the whole grid): add() records a point's pixel and value; finish() combines the values
/// that land on each pixel (in the order they were added) and fills the footprint, pixels ascending.
class FootprintSplat {
 public:
  FootprintSplat(const MapGrid& grid, int radius, bool mean_rule) : g_(grid), r_(radius), mean_(mean_rule) {}

  void add(int u0, int v0, float value) { splats_.push_back({u0, v0, value}); }

  /// The footprint of the added points; `seen(idx)`: whether the camera saw the object at pixel idx.
  template <class Seen>
  void finish(ObjectFootprint& fp, Seen&& seen) {
    fp = ObjectFootprint{};
    if (splats_.empty()) return;
    const SplatBox box = SplatBox::around(splats_, r_, g_);
    sum_.assign(box.cells(), 0.0f);
    hits_.assign(box.cells(), 0);
    for (const Splat& s : splats_)
      box.square(s.u, s.v, r_, [&](std::size_t at) {
        sum_[at] = mean_ ? sum_[at] + s.value : std::max(sum_[at], s.value);
        ++hits_[at];
      });
    double total = 0.0;
    for (int v = box.v_lo; v < box.v_lo + box.height; ++v)
      for (int u = box.u_lo; u < box.u_lo + box.width; ++u) {
        const std::size_t at = box.at(u, v);
        if (hits_[at] == 0) continue;
        const int idx = v * g_.width + u;
        const float val = mean_ ? sum_[at] / static_cast<float>(hits_[at]) : sum_[at];
        fp.pixels.push_back(idx);
        fp.uncertainty.push_back(val);
        fp.seen.push_back(seen(idx) ? 1 : 0);
        total += val;
        if (fp.argmax < 0 || val > fp.max) fp.max = val, fp.argmax = idx;
        if (fp.argmin < 0 || val < fp.min) fp.min = val, fp.argmin = idx;
      }
    fp.mean = static_cast<float>(total / static_cast<double>(fp.pixels.size()));
  }

 private:
  struct Splat {
    int u, v;
    float value;
  };
  MapGrid g_;
  int r_;
  bool mean_;
  std::vector<Splat> splats_;
  std::vector<float> sum_;  // per box cell: the sum (mean rule) or the maximum
  std::vector<int> hits_;   // per box cell: points splatted there
};

/// Writes object `label`'s footprint into the map: a pixel belongs to the object of the highest
/// value there (the first written of equal ones). Called in object order.
inline void write_footprint(UncertaintyMap& m, const ObjectFootprint& fp, std::uint16_t label) {
  for (std::size_t j = 0; j < fp.pixels.size(); ++j) {
    const std::size_t idx = static_cast<std::size_t>(fp.pixels[j]);
    const float u = fp.uncertainty[j];
    float& global = m.uncertainty.data[idx];
    std::uint16_t& owner = m.owner.data[idx];
    if (owner == 0 || u > global) global = u, owner = label;
  }
}

/// The uncertainty map of `n` objects whose footprints `footprint(k, fp)` builds independently, on
/// up to `threads` threads (0 = all cores), then written into the map in object order: the
/// result does not depend on the thread count.
template <class Footprint>
UncertaintyMap assemble_map(const MapGrid& g, std::size_t n, int threads, Footprint&& footprint) {
  UncertaintyMap m;
  m.grid = g;
  m.uncertainty = Image<float>(g.width, g.height, 0.0f);
  m.owner = Image<std::uint16_t>(g.width, g.height, 0);
  m.objects.resize(n);
  parallel_for(n, threads, [&](std::size_t k) { footprint(k, m.objects[k]); });
  for (std::size_t k = 0; k < n; ++k) write_footprint(m, m.objects[k], static_cast<std::uint16_t>(k + 1));
  return m;
}

/// Builds the height map from an observation and the uncertainty map from fused estimates.
///
/// The unseen-pixel rule (docs/method.md step 5): a completed point of object k counts as
/// seen when the observed instance map shows object k at the point's pixel; every other point
/// (hidden under or behind another object, outside the camera's view, or where the camera saw
/// the table although the completion claims the object) has its fused value u raised to
///   u' = 1 - (1 - u) * (1 - unseen_raise)          (unseen_raise = 0.5 by default),
/// i.e. halfway to 1, before it is splatted (so the splat ring around a seen object does not
/// count as unseen). ObjectFootprint::seen marks the pixels where the camera saw the object.
/// Why this rule: it keeps u' in [0, 1] without clamping (an additive bonus
/// would saturate and flatten the map), it is monotone (the estimator's ordering inside the unseen
/// region survives, so Eq. (9)'s max -> min direction still means something there), and it makes
/// an unseen pixel never less uncertain than a seen one of the same fused value.
struct MapBuilder {
  struct Settings {
    MapGrid grid;
    int splat_radius = 1;       ///< each completed point marks a (2r+1)^2 pixel square
    float unseen_raise = 0.5f;  ///< fraction of the way to 1 that unseen pixels are raised
    /// How the points that land on one pixel combine: the highest value (the conservative
    /// reading) or their mean (docs/uncertainty.md: one stray proposal does not paint its
    /// whole column).
    PixelRule pixel = PixelRule::mean;
    /// A completed point counts as seen when its object is observed within this many map pixels
    /// of the point's pixel (0: at that pixel only). Absorbs the pixel or two by which completed
    /// walls fall outside the observed outline (docs/uncertainty.md).
    int seen_tolerance = 0;
  };
  Settings settings;

  /// Height map of world points with per-point labels (0 = table, k = estimates[k - 1]).
  HeightMap heights(const Cloud& points, const std::vector<std::uint16_t>& labels) const {
    CLUTTEREST_CHECK(static_cast<Eigen::Index>(labels.size()) == points.cols(),
                     "MapBuilder::heights: " + std::to_string(points.cols()) + " points but " +
                         std::to_string(labels.size()) + " labels");
    HeightMap m = empty_heights();
    for (Eigen::Index i = 0; i < points.cols(); ++i) add_height(m, points.col(i), labels[static_cast<std::size_t>(i)]);
    return m;
  }

  /// Height map of an observation. Mask ids are mapped to estimate indices through
  /// ObjectEstimate::instance; ids without an estimate (and the background) get label 0. The
  /// points are those of depth_to_cloud(obs.depth, obs.camera), in its order. The pixels are
  /// unprojected on up to `threads` threads (0 = all cores); the map does not depend on the count.
  HeightMap heights(const Observation& obs, const std::vector<ObjectEstimate>& estimates, int threads = 1) const;

  /// Projects each estimate's completed points (and its hidden extent, ObjectEstimate::hidden)
  /// with their fused uncertainties (per pixel combined by Settings::pixel), applies the unseen-pixel rule
  /// against `observed`, and summarises each object. Objects are splatted on up to `threads`
  /// threads (0 = all cores); the map does not depend on the count.
  UncertaintyMap uncertainty(const std::vector<ObjectEstimate>& estimates, const HeightMap& observed,
                             int threads = 1) const;

 private:
  HeightMap empty_heights() const {
    const MapGrid& g = settings.grid;
    g.validate();
    HeightMap m;
    m.grid = g;
    m.height = Image<float>(g.width, g.height, std::numeric_limits<float>::quiet_NaN());
    m.instance = Image<std::uint16_t>(g.width, g.height, 0);
    return m;
  }
  /// The highest point per pixel sets its height and instance.
  static void add_height(HeightMap& m, const Vec3& p, std::uint16_t label) {
    if (!p.allFinite()) return;
    int u = 0, v = 0;
    if (!m.grid.pixel(p.x(), p.y(), u, v)) return;
    keep_highest(m, static_cast<std::size_t>(v) * static_cast<std::size_t>(m.grid.width) + static_cast<std::size_t>(u),
                 p.z(), label);
  }
  /// Map pixel c (Image's index) keeps z and label when z is its first or a strictly higher point.
  static void keep_highest(HeightMap& m, std::size_t c, float z, std::uint16_t label) {
    float& h = m.height.data[c];
    if (std::isnan(h) || z > h) {
      h = z;
      m.instance.data[c] = label;
    }
  }
};

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE HeightMap MapBuilder::heights(const Observation& obs, const std::vector<ObjectEstimate>& estimates,
                                                int threads) const {
  CLUTTEREST_CHECK(obs.mask.width == obs.depth.width && obs.mask.height == obs.depth.height,
                   "MapBuilder::heights: instance mask is " + std::to_string(obs.mask.width) + " x " +
                       std::to_string(obs.mask.height) + " but depth is " + std::to_string(obs.depth.width) + " x " +
                       std::to_string(obs.depth.height));
  const Camera& camera = obs.camera;
  camera.validate();
  CLUTTEREST_CHECK(obs.depth.width == camera.intrinsics.width && obs.depth.height == camera.intrinsics.height,
                   "MapBuilder::heights: depth image size " + std::to_string(obs.depth.width) + " x " +
                       std::to_string(obs.depth.height) + " does not match the camera's " +
                       std::to_string(camera.intrinsics.width) + " x " + std::to_string(camera.intrinsics.height));
  std::vector<std::uint16_t> label_of(std::size_t{1} << 16, 0);  // mask id -> label (a later estimate wins)
  for (std::size_t k = 0; k < estimates.size(); ++k) {
    const int id = estimates[k].instance;
    if (id > 0 && id < (1 << 16)) label_of[static_cast<std::size_t>(id)] = static_cast<std::uint16_t>(k + 1);
  }
  HeightMap m = empty_heights();
  auto world = [&](int u, int v, Vec3& p) {
    const float d = obs.depth(u, v);
    if (!(d > 0.0f) || !std::isfinite(d)) return false;
    p = camera.camera_to_world * camera.unproject(static_cast<float>(u), static_cast<float>(v), d);
    return true;
  };
  if (resolve_threads(threads) <= 1) {
    Vec3 p;
    for (int v = 0; v < obs.depth.height; ++v)
      for (int u = 0; u < obs.depth.width; ++u)
        if (world(u, v, p)) add_height(m, p, label_of[obs.mask(u, v)]);
    return m;
  }
  // Unprojected and binned in bands of rows on the threads, then kept in pixel order (the
  // first of equal heights wins, as above): the map does not depend on the thread count.
  const int w = obs.depth.width, rows = obs.depth.height, band = 16;
  std::vector<std::int32_t> cell(static_cast<std::size_t>(w) * static_cast<std::size_t>(rows), -1);
  std::vector<float> z(cell.size());
  parallel_for(static_cast<std::size_t>((rows + band - 1) / band), threads, [&](std::size_t b) {
    Vec3 p;
    for (int v = static_cast<int>(b) * band; v < std::min(rows, (static_cast<int>(b) + 1) * band); ++v)
      for (int u = 0; u < w; ++u) {
        int mu = 0, mv = 0;
        if (!world(u, v, p) || !p.allFinite() || !m.grid.pixel(p.x(), p.y(), mu, mv)) continue;
        const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
        cell[i] = mv * m.grid.width + mu;
        z[i] = p.z();
      }
  });
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      if (cell[i] >= 0) keep_highest(m, static_cast<std::size_t>(cell[i]), z[i], label_of[obs.mask(u, v)]);
    }
  return m;
}
#endif

#if CLUTTEREST_DEFINE
CLUTTEREST_INLINE UncertaintyMap MapBuilder::uncertainty(const std::vector<ObjectEstimate>& estimates,
                                                         const HeightMap& observed, int threads) const {
  const MapGrid& g = settings.grid;
  g.validate();
  CLUTTEREST_CHECK(settings.splat_radius >= 0 && settings.splat_radius < 50,
                   "MapBuilder: splat_radius must be in [0, 50), got " + std::to_string(settings.splat_radius));
  CLUTTEREST_CHECK(settings.unseen_raise >= 0.0f && settings.unseen_raise <= 1.0f,
                   "MapBuilder: unseen_raise must be in [0, 1], got " + std::to_string(settings.unseen_raise));
  CLUTTEREST_CHECK(settings.seen_tolerance >= 0 && settings.seen_tolerance < 50,
                   "MapBuilder: seen_tolerance must be in [0, 50), got " + std::to_string(settings.seen_tolerance));
  CLUTTEREST_CHECK(observed.height.width == g.width && observed.height.height == g.height &&
                       observed.instance.width == g.width && observed.instance.height == g.height,
                   "MapBuilder::uncertainty: the height map's size does not match the grid");
  CLUTTEREST_CHECK(estimates.size() < 65535, "MapBuilder: too many objects");
  const bool mean_rule = settings.pixel == PixelRule::mean;
  const int r = settings.splat_radius;
  const float keep = 1.0f - settings.unseen_raise;
  return assemble_map(g, estimates.size(), threads, [&](std::size_t k, ObjectFootprint& fp) {
    const ObjectEstimate& e = estimates[k];
    const std::uint16_t label = static_cast<std::uint16_t>(k + 1);
    check_estimate_sizes(e, "MapBuilder::uncertainty: object " + std::to_string(k));
    FootprintSplat splat(g, r, mean_rule);
    const Eigen::Index ns = e.shape.points.cols();
    for (Eigen::Index i = 0; i < ns + e.hidden.cols(); ++i) {  // the shape, then its hidden extent
      const Vec3 p = i < ns ? Vec3(e.shape.points.col(i)) : Vec3(e.hidden.col(i - ns));
      const float f = i < ns ? e.fused[i] : e.hidden_fused[i - ns];
      if (!p.allFinite() || !std::isfinite(f)) continue;
      int u0 = 0, v0 = 0;
      if (!g.pixel(p.x(), p.y(), u0, v0)) continue;
      // The unseen-pixel rule is judged at the point's own pixel, then the value is splatted:
      // the splat ring must not turn into "unseen" table pixels.
      const float c = std::clamp(f, 0.0f, 1.0f);
      splat.add(u0, v0,
                seen_near(observed.instance, u0, v0, label, settings.seen_tolerance) ? c : 1.0f - (1.0f - c) * keep);
    }
    splat.finish(fp, [&](int idx) { return observed.instance.data[static_cast<std::size_t>(idx)] == label; });
  });
}
#endif

}  // namespace clutterest
