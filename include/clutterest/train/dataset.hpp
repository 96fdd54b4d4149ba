#pragma once
// A training set of prepared views: rendered once (in parallel, deterministic per view index),
// cached in a binary file, and turned into shape and scale examples per epoch.

#include "clutterest/train/examples.hpp"

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "clutterest/core/parallel.hpp"
#include "clutterest/train/views.hpp"

namespace clutterest {

struct DatasetSettings {
  ViewSettings view;
  ExampleSettings examples;
  std::uint64_t seed = 1;  ///< view i uses derive_seed(seed, i)
  int threads = 2;
};

/// View i of a dataset: sample_view with derive_seed(seed, i), prepared for training.
inline PreparedView dataset_view(const std::vector<ObjectModel>& objects, const DatasetSettings& s,
                                 std::uint64_t index) {
  const std::uint64_t seed = derive_seed(s.seed, index);
  const View v = sample_view(objects, s.view, seed);
  return prepare_view(v.partial, v.mesh, v.object, v.category, v.deformation, v.pose, s.examples,
                      derive_seed(seed, 77));
}

/// Views [first, first + count), in parallel; `progress(done)` is called from the calling thread
/// side after every chunk (may be empty).
template <class Progress>
std::vector<PreparedView> generate_views(const std::vector<ObjectModel>& objects, const DatasetSettings& s,
                                         std::uint64_t first, std::size_t count, Progress&& progress) {
  std::vector<PreparedView> out(count);
  const std::size_t chunk = 256;
  for (std::size_t b = 0; b < count; b += chunk) {
    const std::size_t n = std::min(chunk, count - b);
    parallel_for(n, s.threads, [&](std::size_t i) { out[b + i] = dataset_view(objects, s, first + b + i); });
    progress(b + n);
  }
  return out;
}

namespace detail {
template <class T>
void put(std::ofstream& f, const T& x) {
  f.write(reinterpret_cast<const char*>(&x), sizeof(T));
}
template <class T>
void get(std::ifstream& f, T& x) {
  f.read(reinterpret_cast<char*>(&x), sizeof(T));
}
}  // namespace detail

/// Binary cache of prepared views (this machine's byte order; a cache, not an exchange format).
/// `key` identifies the generation settings; load_views rejects a file with another key.
inline void save_views(const std::string& path, const std::vector<PreparedView>& views, std::uint64_t key) {
  std::ofstream f(path, std::ios::binary);
  CLUTTEREST_CHECK(f.good(), "save_views: cannot write '" + path + "'");
  f.write("CLTVIEW1", 8);
  detail::put(f, key);
  detail::put(f, static_cast<std::uint64_t>(views.size()));
  for (const PreparedView& v : views) {
    detail::put(f, static_cast<std::int32_t>(v.object));
    detail::put(f, static_cast<std::uint32_t>(v.category.size()));
    f.write(v.category.data(), static_cast<std::streamsize>(v.category.size()));
    f.write(reinterpret_cast<const char*>(v.deformation.data()), 3 * sizeof(float));
    f.write(reinterpret_cast<const char*>(v.pose.matrix().data()), 16 * sizeof(float));
    f.write(reinterpret_cast<const char*>(v.world_to_object.matrix().data()), 16 * sizeof(float));
    f.write(reinterpret_cast<const char*>(v.normalization.center.data()), 3 * sizeof(float));
    detail::put(f, v.normalization.scale);
    f.write(reinterpret_cast<const char*>(v.factors.data()), 3 * sizeof(float));
    detail::put(f, static_cast<std::uint64_t>(v.prism.cols()));
    f.write(reinterpret_cast<const char*>(v.prism.data()),
            static_cast<std::streamsize>(v.prism.size() * sizeof(float)));
    f.write(reinterpret_cast<const char*>(v.visible.data()), static_cast<std::streamsize>(v.visible.size()));
  }
  CLUTTEREST_CHECK(f.good(), "save_views: writing '" + path + "' failed");
}

inline std::vector<PreparedView> load_views(const std::string& path, std::uint64_t key) {
  std::ifstream f(path, std::ios::binary);
  CLUTTEREST_CHECK(f.good(), "load_views: cannot read '" + path + "'");
  char magic[8];
  f.read(magic, 8);
  CLUTTEREST_CHECK(f.good() && std::string(magic, 8) == "CLTVIEW1", "load_views: '" + path + "' is not a view cache");
  std::uint64_t k = 0, n = 0;
  detail::get(f, k);
  CLUTTEREST_CHECK(k == key, "load_views: '" + path + "' was generated with other settings");
  detail::get(f, n);
  std::vector<PreparedView> views(n);
  for (PreparedView& v : views) {
    std::int32_t obj = 0;
    std::uint32_t len = 0;
    detail::get(f, obj);
    detail::get(f, len);
    CLUTTEREST_CHECK(f.good() && len < 1024, "load_views: '" + path + "' is corrupt");
    v.object = obj;
    v.category.resize(len);
    f.read(v.category.data(), len);
    f.read(reinterpret_cast<char*>(v.deformation.data()), 3 * sizeof(float));
    f.read(reinterpret_cast<char*>(v.pose.matrix().data()), 16 * sizeof(float));
    f.read(reinterpret_cast<char*>(v.world_to_object.matrix().data()), 16 * sizeof(float));
    f.read(reinterpret_cast<char*>(v.normalization.center.data()), 3 * sizeof(float));
    detail::get(f, v.normalization.scale);
    f.read(reinterpret_cast<char*>(v.factors.data()), 3 * sizeof(float));
    std::uint64_t m = 0;
    detail::get(f, m);
    CLUTTEREST_CHECK(f.good() && m < (1u << 24), "load_views: '" + path + "' is corrupt");
    v.prism.resize(3, static_cast<Eigen::Index>(m));
    v.visible.resize(m);
    f.read(reinterpret_cast<char*>(v.prism.data()), static_cast<std::streamsize>(v.prism.size() * sizeof(float)));
    f.read(reinterpret_cast<char*>(v.visible.data()), static_cast<std::streamsize>(m));
  }
  CLUTTEREST_CHECK(f.good(), "load_views: '" + path + "' is truncated");
  return views;
}

}  // namespace clutterest
