#pragma once
// The model file: one versioned binary holding named hyper-networks (the shape and the scale
// network), each with its architecture and tensors, plus free-form metadata key/values.
// Specified byte for byte in docs/model-format.md. Every failure to load throws
// clutterest::Error naming the problem: truncated, bad magic, unsupported version, corrupted
// (checksum), malformed payload, missing network, wrong architecture.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "clutterest/core/config.hpp"
#include "clutterest/core/error.hpp"
#include "clutterest/nn/hyper_network.hpp"
#include "clutterest/nn/layers.hpp"

namespace clutterest::nn {

inline constexpr char kModelMagic[8] = {'C', 'L', 'T', 'R', 'M', 'O', 'D', '\x1a'};
inline constexpr std::uint32_t kModelVersion = 1;
inline constexpr std::size_t kModelHeaderSize = 24;  // magic, version, reserved, payload size
inline constexpr std::size_t kModelTrailerSize = 8;  // FNV-1a 64 checksum

/// One network of a model file.
struct NetworkRecord {
  std::string name;
  HyperNetworkArchitecture architecture;
  std::vector<std::pair<std::string, Matrix>> tensors;  ///< in HyperNetwork::parameters() order
};

struct ModelFile {
  std::vector<std::pair<std::string, std::string>> metadata;
  std::vector<NetworkRecord> networks;

  bool has_network(const std::string& name) const {
    for (const auto& n : networks)
      if (n.name == name) return true;
    return false;
  }
  const NetworkRecord& network(const std::string& name) const {
    for (const auto& n : networks)
      if (n.name == name) return n;
    throw Error("model file has no network named '" + name + "'");
  }
  /// Metadata value of `key`, or `fallback` when absent.
  std::string meta(const std::string& key, const std::string& fallback = "") const {
    for (const auto& [k, v] : metadata)
      if (k == key) return v;
    return fallback;
  }
  void set_meta(const std::string& key, const std::string& value) {
    for (auto& [k, v] : metadata)
      if (k == key) {
        v = value;
        return;
      }
    metadata.emplace_back(key, value);
  }
};

/// FNV-1a 64-bit hash (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
inline std::uint64_t fnv1a64(const std::uint8_t* data, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

namespace detail {
class Writer {
 public:
  std::vector<std::uint8_t> bytes;
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void u64(std::uint64_t v) {
    for (int k = 0; k < 8; ++k) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void f32(float f) {
    std::uint32_t v;
    std::memcpy(&v, &f, 4);
    u32(v);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
  void ints(const std::vector<int>& v) {
    u32(static_cast<std::uint32_t>(v.size()));
    for (int x : v) u32(static_cast<std::uint32_t>(x));
  }
};

class Reader {
 public:
  Reader(const std::uint8_t* d, std::size_t n, std::string what) : d_(d), n_(n), what_(std::move(what)) {}
  std::uint32_t u32() {
    need(4);
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(d_[pos_ + k]) << (8 * k);
    pos_ += 4;
    return v;
  }
  std::uint64_t u64() {
    need(8);
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(d_[pos_ + k]) << (8 * k);
    pos_ += 8;
    return v;
  }
  float f32() {
    const std::uint32_t v = u32();
    float f;
    std::memcpy(&f, &v, 4);
    return f;
  }
  std::string str() {
    const std::uint32_t len = u32();
    need(len);
    std::string s(reinterpret_cast<const char*>(d_ + pos_), len);
    pos_ += len;
    return s;
  }
  std::vector<int> ints(std::uint32_t max_count = 1024) {
    const std::uint32_t n = u32();
    if (n > max_count) malformed("a list of " + std::to_string(n) + " widths");
    std::vector<int> v(n);
    for (auto& x : v) x = static_cast<int>(u32());
    return v;
  }
  bool done() const { return pos_ == n_; }
  [[noreturn]] void malformed(const std::string& why) const {
    throw Error(what_ + ": malformed model payload (" + why + " at byte " + std::to_string(kModelHeaderSize + pos_) +
                ")");
  }

 private:
  void need(std::size_t k) const {
    if (n_ - pos_ < k) malformed("field runs past the end of the payload");
  }
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t pos_ = 0;
  std::string what_;
};
}  // namespace detail

/// The file's bytes (docs/model-format.md).
CLUTTEREST_INLINE std::vector<std::uint8_t> serialize_model(const ModelFile& m)
#if CLUTTEREST_DEFINE
{
  detail::Writer p;
  p.u32(static_cast<std::uint32_t>(m.metadata.size()));
  for (const auto& [k, v] : m.metadata) {
    p.str(k);
    p.str(v);
  }
  p.u32(static_cast<std::uint32_t>(m.networks.size()));
  for (const auto& n : m.networks) {
    p.str(n.name);
    const HyperNetworkArchitecture& a = n.architecture;
    p.u32(static_cast<std::uint32_t>(a.encoder.in_channels));
    p.ints(a.encoder.widths);
    p.ints(a.trunk);
    p.ints(a.implicit.widths);
    p.f32(a.implicit.leaky_slope);
    p.u32(static_cast<std::uint32_t>(n.tensors.size()));
    for (const auto& [name, t] : n.tensors) {
      p.str(name);
      p.u32(static_cast<std::uint32_t>(t.rows()));
      p.u32(static_cast<std::uint32_t>(t.cols()));
      for (Eigen::Index i = 0; i < t.size(); ++i) p.f32(t.data()[i]);
    }
  }
  detail::Writer f;
  f.bytes.insert(f.bytes.end(), kModelMagic, kModelMagic + 8);
  f.u32(kModelVersion);
  f.u32(0);
  f.u64(p.bytes.size());
  f.bytes.insert(f.bytes.end(), p.bytes.begin(), p.bytes.end());
  f.u64(fnv1a64(f.bytes.data(), f.bytes.size()));
  return f.bytes;
}
#else
    ;
#endif

/// Parses and verifies a model file's bytes; `what` names the source in error messages.
CLUTTEREST_INLINE ModelFile parse_model(const std::vector<std::uint8_t>& b, const std::string& what = "model")
#if CLUTTEREST_DEFINE
{
  const std::size_t n = b.size();
  if (n >= 8 && std::memcmp(b.data(), kModelMagic, 8) != 0)
    throw Error(what + ": not a clutterest model file (bad magic)");
  if (n < kModelHeaderSize + kModelTrailerSize)
    throw Error(what + ": model file is truncated (" + std::to_string(n) + " bytes, shorter than the header)");
  detail::Reader h(b.data() + 8, kModelHeaderSize - 8, what);
  const std::uint32_t version = h.u32();
  if (version != kModelVersion)
    throw Error(what + ": unsupported model file version " + std::to_string(version) + " (this build reads version " +
                std::to_string(kModelVersion) + ")");
  h.u32();  // reserved
  const std::uint64_t payload = h.u64();
  if (payload > n || n - kModelHeaderSize - kModelTrailerSize < payload)
    throw Error(what + ": model file is truncated (" + std::to_string(n) + " bytes, the header says " +
                std::to_string(payload + kModelHeaderSize + kModelTrailerSize) + ")");
  if (n != payload + kModelHeaderSize + kModelTrailerSize)
    throw Error(what + ": model file is corrupted (" +
                std::to_string(n - payload - kModelHeaderSize - kModelTrailerSize) +
                " unexpected bytes after the checksum)");
  detail::Reader t(b.data() + kModelHeaderSize + payload, kModelTrailerSize, what);
  const std::uint64_t stored = t.u64();
  if (stored != fnv1a64(b.data(), kModelHeaderSize + payload))
    throw Error(what + ": model file is corrupted (checksum mismatch)");

  detail::Reader r(b.data() + kModelHeaderSize, payload, what);
  ModelFile m;
  const std::uint32_t metas = r.u32();
  for (std::uint32_t i = 0; i < metas; ++i) {
    std::string k = r.str();
    m.metadata.emplace_back(std::move(k), r.str());
  }
  const std::uint32_t nets = r.u32();
  for (std::uint32_t i = 0; i < nets; ++i) {
    NetworkRecord rec;
    rec.name = r.str();
    rec.architecture.encoder.in_channels = static_cast<int>(r.u32());
    rec.architecture.encoder.widths = r.ints();
    rec.architecture.trunk = r.ints();
    rec.architecture.implicit.widths = r.ints();
    rec.architecture.implicit.leaky_slope = r.f32();
    const std::uint32_t tensors = r.u32();
    for (std::uint32_t k = 0; k < tensors; ++k) {
      std::string name = r.str();
      const std::uint32_t rows = r.u32(), cols = r.u32();
      if (static_cast<std::uint64_t>(rows) * cols * 4 > payload)
        r.malformed("tensor '" + name + "' larger than the payload");
      Matrix v(rows, cols);
      for (Eigen::Index e = 0; e < v.size(); ++e) v.data()[e] = r.f32();
      rec.tensors.emplace_back(std::move(name), std::move(v));
    }
    m.networks.push_back(std::move(rec));
  }
  if (!r.done()) r.malformed("unexpected bytes after the last network");
  return m;
}
#else
    ;
#endif

inline void save_model(const std::string& path, const ModelFile& m) {
  const std::vector<std::uint8_t> bytes = serialize_model(m);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  CLUTTEREST_CHECK(f.good(), "save_model: cannot open '" + path + "' for writing");
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  CLUTTEREST_CHECK(f.good(), "save_model: writing '" + path + "' failed");
}

inline ModelFile load_model(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  CLUTTEREST_CHECK(f.good(), "load_model: cannot open '" + path + "'");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return parse_model(bytes, path);
}

/// The record of a network (its architecture and every tensor) under `name`.
inline NetworkRecord make_record(const std::string& name, const HyperNetwork& net) {
  NetworkRecord r;
  r.name = name;
  r.architecture = net.architecture;
  for (const auto& [tname, t] : net.parameters()) r.tensors.emplace_back(tname, t->value);
  return r;
}

/// Builds the network a record describes. Throws "wrong architecture" when the record's tensors
/// do not match its architecture, or when `expected` is given and differs from it.
CLUTTEREST_INLINE HyperNetwork network_from_record(const NetworkRecord& r,
                                                   const HyperNetworkArchitecture* expected = nullptr)
#if CLUTTEREST_DEFINE
{
  const std::string who = "network '" + r.name + "'";
  if (expected && !(*expected == r.architecture))
    throw Error(who + ": wrong architecture (the file's architecture differs from the expected one)");
  try {
    r.architecture.validate();
  } catch (const Error& e) {
    throw Error(who + ": wrong architecture (" + e.what() + ")");
  }
  // Count the architecture's parameters without allocating: a hostile file may describe a
  // network of terabytes; the tensors it actually holds are bounded by its payload.
  double expected_values = 0.0;
  {
    const auto& a = r.architecture;
    double in = a.encoder.in_channels;
    for (int w : a.encoder.widths) expected_values += (in + 1.0) * w, in = w;
    for (int w : a.trunk) expected_values += (in + 1.0) * w, in = w;
    double implicit = 0.0;
    for (int l = 0; l < a.implicit.layers(); ++l)
      implicit += (static_cast<double>(a.implicit.in(l)) + 2.0) * a.implicit.out(l);
    expected_values += (in + 1.0) * implicit;
  }
  double stored_values = 0.0;
  for (const auto& [name, value] : r.tensors) stored_values += static_cast<double>(value.size());
  if (expected_values != stored_values)
    throw Error(who + ": wrong architecture (the architecture has " +
                std::to_string(static_cast<long long>(std::min(expected_values, 9e18))) +
                " parameters, the file holds " + std::to_string(static_cast<long long>(stored_values)) + ")");
  HyperNetwork net(r.architecture, 1);
  auto params = net.parameters();
  if (params.size() != r.tensors.size())
    throw Error(who + ": wrong architecture (" + std::to_string(r.tensors.size()) +
                " tensors in the file, the architecture has " + std::to_string(params.size()) + ")");
  for (std::size_t k = 0; k < params.size(); ++k) {
    const auto& [name, value] = r.tensors[k];
    Tensor& t = *params[k].tensor;
    if (name != params[k].name || value.rows() != t.value.rows() || value.cols() != t.value.cols())
      throw Error(who + ": wrong architecture (tensor " + std::to_string(k) + " is '" + name + "' " +
                  std::to_string(value.rows()) + " x " + std::to_string(value.cols()) + ", expected '" +
                  params[k].name + "' " + std::to_string(t.value.rows()) + " x " + std::to_string(t.value.cols()) +
                  ")");
    if (!value.allFinite()) throw Error(who + ": tensor '" + name + "' contains NaN or infinity");
    t.value = value;
  }
  return net;
}
#else
    ;
#endif

/// The network `name` of a model file (optionally checked against an expected architecture).
inline HyperNetwork load_network(const ModelFile& m, const std::string& name,
                                 const HyperNetworkArchitecture* expected = nullptr) {
  return network_from_record(m.network(name), expected);
}

}  // namespace clutterest::nn
