// The episode viewer's writer (clutterest_app/viewer.hpp); the page itself is viewer_page.cpp.
#include "clutterest_app/viewer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <thread>

#include "clutterest/core/error.hpp"
#include "clutterest_app/atomic_file.hpp"
#include "clutterest_app/draw.hpp"

namespace clutterest_app {

using clutterest::Cloud;
using clutterest::ExplorationStep;
using clutterest::Vec3;
using nlohmann::json;

std::string viewer_page(const std::string& data_json);  // viewer_page.cpp

namespace {

constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Every blob once: identical clouds (an unchanged object keeps its estimate) are stored once.
struct Blobs {
  json list = json::array();
  std::map<std::string, int> index;
  int add(const std::vector<std::uint8_t>& bytes) {
    if (bytes.empty()) return -1;
    std::string b = base64_encode(bytes);
    auto [it, fresh] = index.emplace(std::move(b), static_cast<int>(list.size()));
    if (fresh) list.push_back(it->first);
    return it->second;
  }
};

/// Every `stride`-th column, so that at most `max` remain (max <= 0: all).
Cloud thin(const Cloud& c, int max, int* stride_out = nullptr) {
  const int stride = max > 0 && c.cols() > max ? static_cast<int>((c.cols() + max - 1) / max) : 1;
  if (stride_out) *stride_out = stride;
  if (stride == 1) return c;
  Cloud out(3, (c.cols() + stride - 1) / stride);
  for (Eigen::Index i = 0, j = 0; i < c.cols(); i += stride, ++j) out.col(j) = c.col(i);
  return out;
}
clutterest::Scalars thin(const clutterest::Scalars& v, int stride) {
  if (stride == 1) return v;
  clutterest::Scalars out((v.size() + stride - 1) / stride);
  for (Eigen::Index i = 0, j = 0; i < v.size(); i += stride, ++j) out[j] = v[i];
  return out;
}

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

void grow(Vec3& lo, Vec3& hi, const Cloud& c) {
  if (c.cols() == 0) return;
  lo = lo.cwiseMin(c.rowwise().minCoeff());
  hi = hi.cwiseMax(c.rowwise().maxCoeff());
}

void check_finite(const Cloud& c, const std::string& what) {
  CLUTTEREST_CHECK(c.allFinite(), "viewer: " + what + " has NaN or infinite coordinates");
}

}  // namespace

QuantBox QuantBox::around(const Vec3& lo, const Vec3& hi) {
  QuantBox b;
  b.min = lo;
  const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(1e-3f));
  b.step = extent / 65535.0f;
  return b;
}

std::string base64_encode(const std::vector<std::uint8_t>& bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = static_cast<std::uint32_t>(bytes[i]) << 16 |
                            (i + 1 < bytes.size() ? static_cast<std::uint32_t>(bytes[i + 1]) << 8 : 0u) |
                            (i + 2 < bytes.size() ? bytes[i + 2] : 0u);
    out += kB64[n >> 18 & 63];
    out += kB64[n >> 12 & 63];
    out += i + 1 < bytes.size() ? kB64[n >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kB64[n & 63] : '=';
  }
  return out;
}

std::vector<std::uint8_t> base64_decode(const std::string& text) {
  CLUTTEREST_CHECK(text.size() % 4 == 0, "base64: length " + std::to_string(text.size()) + " is not a multiple of 4");
  auto value = [](char c) -> int {
    const char* p = std::find(kB64, kB64 + 64, c);
    return p == kB64 + 64 ? -1 : static_cast<int>(p - kB64);
  };
  std::vector<std::uint8_t> out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    int v[4];
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + k];
      const bool pad = c == '=' && i + 4 == text.size() && k >= 2 && (k == 3 || text[i + 3] == '=');
      v[k] = pad ? 0 : value(c);
      CLUTTEREST_CHECK(v[k] >= 0, std::string("base64: bad character '") + c + "'");
    }
    const std::uint32_t n = static_cast<std::uint32_t>(v[0] << 18 | v[1] << 12 | v[2] << 6 | v[3]);
    out.push_back(static_cast<std::uint8_t>(n >> 16));
    if (text[i + 2] != '=') out.push_back(static_cast<std::uint8_t>(n >> 8 & 255));
    if (text[i + 3] != '=') out.push_back(static_cast<std::uint8_t>(n & 255));
  }
  return out;
}

std::vector<std::uint8_t> quantize_positions(const Cloud& points, const QuantBox& box) {
  std::vector<std::uint8_t> out;
  out.reserve(static_cast<std::size_t>(points.cols()) * 6);
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const float q = std::round((points(a, i) - box.min[a]) / box.step[a]);
      CLUTTEREST_CHECK(q >= -0.5f && q <= 65535.5f,
                       "viewer: point " + std::to_string(i) + " lies outside the quantisation box");
      const auto u = static_cast<std::uint16_t>(std::clamp(q, 0.0f, 65535.0f));
      out.push_back(static_cast<std::uint8_t>(u & 255));
      out.push_back(static_cast<std::uint8_t>(u >> 8));
    }
  }
  return out;
}

Cloud dequantize_positions(const std::vector<std::uint8_t>& bytes, const QuantBox& box) {
  CLUTTEREST_CHECK(bytes.size() % 6 == 0, "viewer: " + std::to_string(bytes.size()) + " bytes are not whole points");
  Cloud out(3, static_cast<Eigen::Index>(bytes.size() / 6));
  for (Eigen::Index i = 0; i < out.cols(); ++i)
    for (int a = 0; a < 3; ++a) {
      const std::size_t k = static_cast<std::size_t>(i) * 6 + static_cast<std::size_t>(a) * 2;
      out(a, i) = box.min[a] + box.step[a] * static_cast<float>(bytes[k] | bytes[k + 1] << 8);
    }
  return out;
}

std::vector<std::uint8_t> quantize_unit(const clutterest::Scalars& values) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(values.size()));
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    const float u = std::isfinite(values[i]) ? std::clamp(values[i], 0.0f, 1.0f) : 1.0f;
    out[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(std::lround(255.0f * u));
  }
  return out;
}

json viewer_data(const ViewerEpisode& ep, const ViewerSettings& settings) {
  const std::size_t ns = ep.steps.size(), no = ep.objects.size();
  CLUTTEREST_CHECK(ns > 0, "viewer: the episode has no steps");
  CLUTTEREST_CHECK(settings.map_stride >= 1, "viewer: map_stride must be >= 1");
  auto per_step = [&](std::size_t size, const char* what) {
    CLUTTEREST_CHECK(size == 0 || size == ns, std::string("viewer: ") + what + " has " + std::to_string(size) +
                                                  " entries for " + std::to_string(ns) + " steps");
  };
  per_step(ep.object_of.size(), "object_of");
  per_step(ep.poses.size(), "poses");
  per_step(ep.off.size(), "off");
  per_step(ep.visible.size(), "visible");
  per_step(ep.paths.size(), "paths");
  for (std::size_t s = 0; s < ns; ++s) {
    const ExplorationStep& st = ep.steps[s];
    const std::string at = " at step " + std::to_string(s);
    for (std::size_t e = 0; e < st.estimates.size(); ++e) {
      const std::string who = "viewer: estimate " + std::to_string(e) + at;
      clutterest::check_estimate_sizes(st.estimates[e], who);
      check_finite(st.estimates[e].partial, who + " (partial)");
      check_finite(st.estimates[e].shape.points, who + " (shape)");
      check_finite(st.estimates[e].hidden, who + " (hidden)");
    }
    if (!ep.object_of.empty()) {
      CLUTTEREST_CHECK(ep.object_of[s].size() == st.estimates.size(),
                       "viewer: object_of has " + std::to_string(ep.object_of[s].size()) + " entries for " +
                           std::to_string(st.estimates.size()) + " estimates" + at);
      for (int k : ep.object_of[s])
        CLUTTEREST_CHECK(k >= -1 && k < static_cast<int>(no),
                         "viewer: object_of names object " + std::to_string(k) + " of " + std::to_string(no) + at);
    }
    if (!ep.poses.empty())
      CLUTTEREST_CHECK(ep.poses[s].size() == no, "viewer: poses" + at + " has " + std::to_string(ep.poses[s].size()) +
                                                     " entries for " + std::to_string(no) + " objects");
    if (!ep.off.empty())
      CLUTTEREST_CHECK(ep.off[s].size() == no, "viewer: off" + at + " has " + std::to_string(ep.off[s].size()) +
                                                   " entries for " + std::to_string(no) + " objects");
    if (!ep.visible.empty())
      CLUTTEREST_CHECK(ep.visible[s].size() == no, "viewer: visible" + at + " has " +
                                                       std::to_string(ep.visible[s].size()) + " entries for " +
                                                       std::to_string(no) + " objects");
  }

  // The truth where it lies at each step, and the box around everything drawn.
  std::vector<std::vector<Cloud>> truth(ns);
  Vec3 lo(-0.5f, -0.5f, 0.0f), hi(0.5f, 0.5f, 0.3f);  // at least the workspace
  for (std::size_t s = 0; s < ns; ++s) {
    for (const clutterest::ObjectEstimate& e : ep.steps[s].estimates) {
      grow(lo, hi, e.partial);
      grow(lo, hi, e.shape.points);
      grow(lo, hi, e.hidden);
    }
    if (!ep.poses.empty()) {
      truth[s].resize(no);
      for (std::size_t k = 0; k < no; ++k) {
        if (ep.objects[k].mesh.empty() || (!ep.off.empty() && ep.off[s][k])) continue;
        truth[s][k] = clutterest::transform(ep.poses[s][k], ep.objects[k].mesh.vertices);
        check_finite(truth[s][k], "true object " + std::to_string(k));
        grow(lo, hi, truth[s][k]);
      }
    }
  }
  const QuantBox box = QuantBox::around(lo, hi);

  Blobs blobs;
  json objects = json::array();
  for (const ViewerObject& o : ep.objects) {
    std::vector<std::uint8_t> faces;
    for (Eigen::Index f = 0; f < o.mesh.faces.cols(); ++f)
      for (int a = 0; a < 3; ++a) {
        const auto v = static_cast<std::uint32_t>(o.mesh.faces(a, f));
        for (int b = 0; b < 4; ++b) faces.push_back(static_cast<std::uint8_t>(v >> (8 * b) & 255));
      }
    objects.push_back({{"id", o.id},
                       {"name", o.name},
                       {"cd_before", o.cd_before},
                       {"cd_after", o.cd_after},
                       {"faces", blobs.add(faces)}});
  }
  json steps = json::array();
  for (std::size_t s = 0; s < ns; ++s) {
    const ExplorationStep& st = ep.steps[s];
    json est = json::array();
    for (std::size_t e = 0; e < st.estimates.size(); ++e) {
      const clutterest::ObjectEstimate& x = st.estimates[e];
      int object = ep.object_of.empty() ? x.instance - 1 : ep.object_of[s][e];
      if (object >= static_cast<int>(no)) object = -1;
      int stride = 1, hstride = 1;
      const Cloud shape = thin(x.shape.points, settings.max_shape_points, &stride);
      const Cloud hidden = thin(x.hidden, settings.max_hidden_points, &hstride);
      json je = {{"instance", x.instance},
                 {"object", object},
                 {"track", e < st.tracks.size() ? st.tracks[e] : -1},
                 {"uncertainty", e < st.object_uncertainty.size() ? st.object_uncertainty[e] : std::nanf("")},
                 {"scale_uncertainty", x.scale.uncertainty},
                 {"fallback", x.shape.fallback},
                 {"points", x.shape.points.cols()},
                 {"partial", blobs.add(quantize_positions(thin(x.partial, settings.max_observed_points), box))},
                 {"shape", blobs.add(quantize_positions(shape, box))},
                 {"shape_u", blobs.add(quantize_unit(thin(x.fused, stride)))},
                 {"hidden", blobs.add(quantize_positions(hidden, box))},
                 {"hidden_u", blobs.add(quantize_unit(thin(x.hidden_fused, hstride)))}};
      est.push_back(je);
    }
    json js = {{"index", st.index}, {"estimates", est}, {"stop", clutterest::to_string(st.stop)}};
    json jt = json::array();
    for (std::size_t k = 0; k < truth[s].size(); ++k)
      if (truth[s][k].cols() > 0)
        jt.push_back({{"object", k}, {"vertices", blobs.add(quantize_positions(truth[s][k], box))}});
    js["truth"] = jt;
    if (!ep.visible.empty()) js["visible"] = ep.visible[s];
    if (st.push) {
      js["push"] = {{"start", vec(st.push->start)}, {"end", vec(st.push->end())}, {"estimate", st.push->object}};
      if (st.outcome) js["push"]["outcome"] = clutterest::to_string(st.outcome->status);
      if (!ep.paths.empty() && !ep.paths[s].empty()) {
        json path = json::array();
        for (const Vec3& p : ep.paths[s]) path.push_back(vec(p));
        js["push"]["path"] = path;
      }
    }
    const clutterest::UncertaintyMap& m = st.uncertainty;
    if (!m.uncertainty.empty()) {
      // One byte per texel: 0 = no object, else 1 + round(254 u) (the block's maximum).
      const int k = settings.map_stride, w = (m.grid.width + k - 1) / k, h = (m.grid.height + k - 1) / k;
      std::vector<std::uint8_t> texels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
      for (int v = 0; v < m.grid.height; ++v)
        for (int u = 0; u < m.grid.width; ++u) {
          if (m.owner(u, v) == 0) continue;
          const float x = std::clamp(std::isfinite(m.uncertainty(u, v)) ? m.uncertainty(u, v) : 1.0f, 0.0f, 1.0f);
          auto& t =
              texels[static_cast<std::size_t>(v / k) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u / k)];
          t = std::max(t, static_cast<std::uint8_t>(1 + std::lround(254.0f * x)));
        }
      js["map"] = {{"width", w},
                   {"height", h},
                   {"x_min", m.grid.x_min},
                   {"y_max", m.grid.y_max},
                   {"resolution", m.grid.resolution * static_cast<float>(k)},
                   {"values", blobs.add(texels)}};
    }
    steps.push_back(js);
  }
  json colormap_knots = json::array();
  for (int i = 0; i <= 8; ++i) {
    const clutterest::Rgb c = colormap(static_cast<float>(i) / 8.0f);
    colormap_knots.push_back({c.r, c.g, c.b});
  }
  return {{"format", "clutterest-viewer"},
          {"version", 1},
          {"title", ep.title},
          {"box", {{"min", vec(box.min)}, {"step", vec(box.step)}}},
          {"colormap", colormap_knots},
          {"objects", objects},
          {"steps", steps},
          {"blobs", blobs.list}};
}

nlohmann::json read_viewer_data(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"clutterest-data\">";
  const std::size_t a = page.find(open);
  CLUTTEREST_CHECK(a != std::string::npos, "viewer: the page holds no clutterest-data script");
  const std::size_t b = page.find("</script>", a);
  CLUTTEREST_CHECK(b != std::string::npos, "viewer: the clutterest-data script is not closed");
  // "</" was written "<\\/", which JSON reads back as "</".
  nlohmann::json j = nlohmann::json::parse(page.substr(a + open.size(), b - a - open.size()), nullptr, false);
  CLUTTEREST_CHECK(!j.is_discarded() && j.is_object() && j.value("format", "") == "clutterest-viewer",
                   "viewer: the embedded data is not a clutterest-viewer object");
  return j;
}

std::vector<clutterest::Vec3> sweep_path(std::span<const clutterest::Vec3> tip_trajectory, float push_z, float band,
                                         std::size_t max_points) {
  CLUTTEREST_CHECK(band >= 0.0f && max_points >= 2, "sweep_path: band must be >= 0 and max_points >= 2");
  std::vector<clutterest::Vec3> low;
  for (const clutterest::Vec3& p : tip_trajectory)
    if (p.z() <= push_z + band) low.push_back(p);
  std::vector<clutterest::Vec3> path;
  const std::size_t stride = std::max<std::size_t>(1, (low.size() + max_points - 1) / max_points);
  for (std::size_t i = 0; i < low.size(); i += stride) path.push_back(low[i]);
  if (!low.empty() && (low.size() - 1) % stride != 0) path.push_back(low.back());
  return path;
}

ViewerFiles write_viewer(const std::string& dir, const ViewerEpisode& episode, const ViewerSettings& settings) {
  namespace fs = std::filesystem;
  ViewerSettings s = settings;
  const fs::path name(s.file_name);
  CLUTTEREST_CHECK(
      !s.file_name.empty() && name.filename() == name && name != "." && name != ".." && name.extension() == ".html",
      "viewer: file_name must be a plain file name ending in .html, got '" + s.file_name + "'");
  auto page_of = [&] {
    std::string text = viewer_data(episode, s).dump();
    for (std::size_t p = text.find("</"); p != std::string::npos; p = text.find("</", p + 3))
      text.replace(p, 2, "<\\/");
    return viewer_page(text);
  };
  std::string page = page_of();
  while (page.size() > s.max_bytes && s.max_shape_points > 64) {  // too large: fewer points per cloud
    s.max_shape_points /= 2, s.max_observed_points /= 2, s.max_hidden_points /= 2;
    page = page_of();
  }
  ViewerFiles files;
  fs::create_directories(fs::path(dir) / "viewer_files");
  std::string three = settings.three_dir;
  if (three.empty()) {
    const char* env = std::getenv("CLUTTEREST_THREE_DIR");
    three = env && *env ? env : "/usr/share/javascript/three";
  }
  const fs::path sources[2] = {fs::path(three) / "build" / "three.min.js",
                               fs::path(three) / "examples" / "js" / "controls" / "OrbitControls.js"};
  for (const fs::path& src : sources) {
    std::error_code ec;
    if (fs::is_regular_file(src, ec)) {
      // Through a temporary and a rename, so that pages written in parallel into one folder
      // never see (or leave) a half-copied file.
      const fs::path to = fs::path(dir) / "viewer_files" / src.filename();
      const fs::path tmp =
          to.string() + ".tmp" + std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id()));
      fs::copy_file(src, tmp, fs::copy_options::overwrite_existing, ec);
      if (!ec) fs::rename(tmp, to, ec);
      CLUTTEREST_CHECK(!ec, "viewer: cannot copy " + src.string() + " to " + to.string() + ": " + ec.message());
    } else if (files.warning.empty()) {
      files.warning = "viewer: " + src.string() +
                      " not found (install libjs-three or set CLUTTEREST_THREE_DIR); the page cannot draw";
    }
  }
  files.html = (fs::path(dir) / s.file_name).string();
  write_text_atomic(files.html, page);
  files.bytes = page.size();
  return files;
}

}  // namespace clutterest_app
