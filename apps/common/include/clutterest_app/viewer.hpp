#pragma once
// The episode viewer: one self-contained viewer.html (three.js from Debian's libjs-three, copied
// beside it into viewer_files/) that shows every step of a run in 3D: observed clouds, completed
// shapes coloured by fused uncertainty (the colormap of draw.hpp), the hidden extent, the true
// meshes as wireframes, the pushes (planned and actual) and the uncertainty map as a plane.
// The embedded data format is docs/viewer.md.

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clutterest/core/types.hpp"
#include "clutterest/explore/exploration_step.hpp"
#include "clutterest/geometry/mesh.hpp"

namespace clutterest_app {

/// One true object, where the truth is known.
struct ViewerObject {
  int id = 0;
  std::string name;
  clutterest::TriangleMesh mesh;                                ///< object frame; empty: no wireframe
  double cd_before = std::numeric_limits<double>::quiet_NaN();  ///< metres
  double cd_after = std::numeric_limits<double>::quiet_NaN();
};

/// What a program keeps of a run; every per-step list is empty or has one entry per step.
struct ViewerEpisode {
  std::string title;
  std::span<const clutterest::ExplorationStep> steps;
  std::vector<ViewerObject> objects;        ///< the truth (may be empty)
  std::vector<std::vector<int>> object_of;  ///< per step, per estimate: index into objects or -1; empty: instance - 1
  std::vector<std::vector<clutterest::Pose>> poses;  ///< per step, per object (wireframes); empty: none
  std::vector<std::vector<std::uint8_t>> off;        ///< per step, per object: off the table (not drawn)
  std::vector<std::vector<double>> visible;          ///< per step, per object: visible fraction
  std::vector<std::vector<clutterest::Vec3>> paths;  ///< per step: the pusher's actual path (empty: as planned)
};

struct ViewerSettings {
  std::string three_dir;  ///< "" = $CLUTTEREST_THREE_DIR, else /usr/share/javascript/three
  // Per cloud: larger clouds are thinned by a fixed stride (every k-th point); <= 0: all.
  int max_shape_points = 1500;
  int max_observed_points = 1000;
  int max_hidden_points = 500;
  int map_stride = 2;  ///< map pixels per texel (the maximum of each block)
  /// write_viewer halves the three limits above until the page is below this size (bytes).
  std::size_t max_bytes = 9'500'000;
  /// The page's name in its folder: several pages may share one folder and its viewer_files/.
  std::string file_name = "viewer.html";
};

/// The quantisation of positions: p = min + q * step, q in [0, 65535] per axis. Round trip
/// error <= step / 2 per axis (plus float rounding).
struct QuantBox {
  clutterest::Vec3 min = clutterest::Vec3::Zero();
  clutterest::Vec3 step = clutterest::Vec3::Ones();
  /// The box of `lo`..`hi` (widened to 1 mm where flat).
  static QuantBox around(const clutterest::Vec3& lo, const clutterest::Vec3& hi);
};

std::string base64_encode(const std::vector<std::uint8_t>& bytes);
std::vector<std::uint8_t> base64_decode(const std::string& text);  ///< throws on bad input
/// uint16 little-endian x, y, z per point; throws on points outside the box.
std::vector<std::uint8_t> quantize_positions(const clutterest::Cloud& points, const QuantBox& box);
clutterest::Cloud dequantize_positions(const std::vector<std::uint8_t>& bytes, const QuantBox& box);
/// One byte per value: round(255 * clamp(u, 0, 1)); error <= 1 / 510.
std::vector<std::uint8_t> quantize_unit(const clutterest::Scalars& values);

/// The data embedded in viewer.html (docs/viewer.md). Throws clutterest::Error on an empty or
/// inconsistent episode.
nlohmann::json viewer_data(const ViewerEpisode& episode, const ViewerSettings& settings = {});

/// The pusher's sweep for ViewerEpisode::paths: the points of a simulated fingertip trajectory
/// within `band` (m) above the push height `push_z`, thinned by a fixed stride to at most about
/// `max_points` (the last point always kept).
std::vector<clutterest::Vec3> sweep_path(std::span<const clutterest::Vec3> tip_trajectory, float push_z,
                                         float band = 0.03f, std::size_t max_points = 64);

/// The data embedded in a page written by write_viewer (the text of viewer.html); throws
/// clutterest::Error when the page holds none or it does not parse.
nlohmann::json read_viewer_data(const std::string& page);

/// What write_viewer wrote.
struct ViewerFiles {
  std::string html;       ///< path of viewer.html
  std::size_t bytes = 0;  ///< its size
  std::string warning;    ///< "" or why the page cannot draw (three.js not found)
};

/// Writes <dir>/<settings.file_name> and copies three.min.js and OrbitControls.js into <dir>/viewer_files/.
ViewerFiles write_viewer(const std::string& dir, const ViewerEpisode& episode, const ViewerSettings& settings = {});

}  // namespace clutterest_app
