#pragma once
// The implementation of pcl/io.hpp: PCL's PCLPointCloud2 blobs to and from clouds, the checks a
// hostile or truncated file must pass before PCL reads it (PCD headers), and the PLY writer.

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>
#include "clutterest/core/types.hpp"
#include "clutterest/pcl/detail/io_types.hpp"

namespace clutterest {

namespace detail {

inline void check_readable_file(const std::string& path, const char* what) {
  std::error_code ec;
  CLUTTEREST_CHECK(std::filesystem::exists(path, ec), std::string(what) + ": '" + path + "': no such file");
  CLUTTEREST_CHECK(std::filesystem::is_regular_file(path, ec),
                   std::string(what) + ": '" + path + "': not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  CLUTTEREST_CHECK(!ec && size > 0, std::string(what) + ": '" + path + "': empty file");
}

inline const ::pcl::PCLPointField* find_field(const ::pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

// Value of a numeric field of point (row, col), whatever its stored type.
inline double field_value(const ::pcl::PCLPointCloud2& blob, const ::pcl::PCLPointField& f, std::size_t row,
                          std::size_t col) {
  const std::uint8_t* p = blob.data.data() + row * blob.row_step + col * blob.point_step + f.offset;
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return static_cast<double>(v);
  };
  switch (f.datatype) {
    case ::pcl::PCLPointField::INT8:
      return get(std::int8_t{});
    case ::pcl::PCLPointField::UINT8:
      return get(std::uint8_t{});
    case ::pcl::PCLPointField::INT16:
      return get(std::int16_t{});
    case ::pcl::PCLPointField::UINT16:
      return get(std::uint16_t{});
    case ::pcl::PCLPointField::INT32:
      return get(std::int32_t{});
    case ::pcl::PCLPointField::UINT32:
      return get(std::uint32_t{});
    case ::pcl::PCLPointField::FLOAT32:
      return get(float{});
    case ::pcl::PCLPointField::FLOAT64:
      return get(double{});
    default:
      return std::nan("");
  }
}

inline std::size_t field_size(std::uint8_t datatype) {
  switch (datatype) {
    case ::pcl::PCLPointField::INT8:
    case ::pcl::PCLPointField::UINT8:
      return 1;
    case ::pcl::PCLPointField::INT16:
    case ::pcl::PCLPointField::UINT16:
      return 2;
    case ::pcl::PCLPointField::INT32:
    case ::pcl::PCLPointField::UINT32:
    case ::pcl::PCLPointField::FLOAT32:
      return 4;
    case ::pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

// x, y, z (and optionally `scalar`) of every point of a parsed file, validated.
inline CloudWithScalars blob_to_cloud(const ::pcl::PCLPointCloud2& blob, const std::string& path, const char* what,
                                      const std::string& scalar) {
  const std::string where = std::string(what) + ": '" + path + "': ";
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  CLUTTEREST_CHECK(n > 0, where + "contains no points");
  std::vector<const ::pcl::PCLPointField*> fields;
  std::vector<std::string> names = {"x", "y", "z"};
  if (!scalar.empty()) names.push_back(scalar);
  for (const std::string& name : names) {
    const ::pcl::PCLPointField* f = find_field(blob, name);
    CLUTTEREST_CHECK(f != nullptr, where + "has no field '" + name + "'");
    const std::size_t size = field_size(f->datatype);
    CLUTTEREST_CHECK(size > 0, where + "field '" + name + "' has an unsupported type");
    CLUTTEREST_CHECK(f->offset + size <= blob.point_step, where + "field '" + name + "' lies outside the point record");
    fields.push_back(f);
  }
  CLUTTEREST_CHECK(blob.row_step >= static_cast<std::size_t>(blob.width) * blob.point_step &&
                       blob.data.size() >= static_cast<std::size_t>(blob.height) * blob.row_step,
                   where + "holds less data than its header announces (truncated?)");
  CloudWithScalars out;
  out.points.resize(3, static_cast<Eigen::Index>(n));
  out.values.resize(scalar.empty() ? 0 : static_cast<Eigen::Index>(n));
  Eigen::Index bad = 0, first_bad = -1;
  for (std::size_t r = 0; r < blob.height; ++r) {
    for (std::size_t c = 0; c < blob.width; ++c) {
      const auto i = static_cast<Eigen::Index>(r * blob.width + c);
      bool finite = true;
      for (int d = 0; d < 3; ++d) {
        const double x = field_value(blob, *fields[d], r, c);
        out.points(d, i) = static_cast<float>(x);
        finite = finite && std::isfinite(out.points(d, i));
      }
      if (!scalar.empty()) {
        out.values[i] = static_cast<float>(field_value(blob, *fields[3], r, c));
        finite = finite && std::isfinite(out.values[i]);
      }
      if (!finite && bad++ == 0) first_bad = i;
    }
  }
  CLUTTEREST_CHECK(bad == 0, where + std::to_string(bad) + " of " + std::to_string(n) +
                                 " points have NaN or infinite values (first: point " + std::to_string(first_bad) +
                                 ")");
  return out;
}

// An unorganised PCLPointCloud2 with float32 fields x, y, z (and `scalar`).
inline ::pcl::PCLPointCloud2 cloud_to_blob(const Cloud& cloud, const Scalars* values, const std::string& scalar) {
  ::pcl::PCLPointCloud2 blob;
  std::vector<std::string> names = {"x", "y", "z"};
  if (values) names.push_back(scalar);
  for (std::size_t k = 0; k < names.size(); ++k) {
    ::pcl::PCLPointField f;
    f.name = names[k];
    f.offset = static_cast<std::uint32_t>(4 * k);
    f.datatype = ::pcl::PCLPointField::FLOAT32;
    f.count = 1;
    blob.fields.push_back(f);
  }
  const auto n = static_cast<std::size_t>(cloud.cols());
  blob.height = 1;
  blob.width = static_cast<std::uint32_t>(n);
  blob.point_step = static_cast<std::uint32_t>(4 * names.size());
  blob.row_step = blob.point_step * blob.width;
  blob.is_bigendian = false;
  blob.is_dense = true;
  blob.data.resize(static_cast<std::size_t>(blob.row_step));
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* p = blob.data.data() + i * blob.point_step;
    std::memcpy(p, cloud.col(static_cast<Eigen::Index>(i)).data(), 12);
    if (values) std::memcpy(p + 12, values->data() + i, 4);
  }
  return blob;
}

inline void check_writable(const Cloud& cloud, const std::string& path, const char* what) {
  CLUTTEREST_CHECK(!path.empty(), std::string(what) + ": empty file name");
  check_cloud(cloud, std::string(what) + ": cloud for '" + path + "'");
}

inline bool is_valid_field_name(const std::string& name) {
  if (name.empty()) return false;
  for (char ch : name) {
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) return false;
  }
  return name != "x" && name != "y" && name != "z";
}

// Pre-flight check of a PCD file before PCL parses it: PCL 1.13's PCDReader dereferences bad
// memory on files without a valid header (e.g. text or random bytes), so the header is validated
// here, and the data size against the header.
inline void check_pcd_file(const std::string& path, const char* what) {
  const std::string where = std::string(what) + ": '" + path + "': ";
  std::ifstream in(path, std::ios::binary);
  CLUTTEREST_CHECK(in.good(), where + "cannot open the file");
  std::vector<std::string> fields;
  std::vector<long> sizes, counts;
  std::vector<std::string> types;
  long width = -1, height = 1, points = -1;
  std::string data;
  std::size_t offset = 0;
  std::string line;
  while (data.empty() && std::getline(in, line)) {
    offset += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    auto read_longs = [&](std::vector<long>& v) {
      long x;
      while (ss >> x) v.push_back(x);
    };
    if (key == "VERSION" || key == "VIEWPOINT") {
    } else if (key == "FIELDS") {
      for (std::string f; ss >> f;) fields.push_back(f);
    } else if (key == "SIZE") {
      read_longs(sizes);
    } else if (key == "COUNT") {
      read_longs(counts);
    } else if (key == "TYPE") {
      for (std::string t; ss >> t;) types.push_back(t);
    } else if (key == "WIDTH") {
      ss >> width;
    } else if (key == "HEIGHT") {
      ss >> height;
    } else if (key == "POINTS") {
      ss >> points;
    } else if (key == "DATA") {
      ss >> data;
      CLUTTEREST_CHECK(!data.empty(), where + "DATA line without a type");
    } else {
      std::string shown = line.substr(0, 40);
      for (char& ch : shown) {
        if (!std::isprint(static_cast<unsigned char>(ch))) ch = '?';
      }
      CLUTTEREST_CHECK(false, where + "not a PCD file (unexpected header line '" + shown + "')");
    }
  }
  CLUTTEREST_CHECK(!data.empty(), where + "not a PCD file (no DATA line)");
  CLUTTEREST_CHECK(!fields.empty() && sizes.size() == fields.size() && types.size() == fields.size() &&
                       (counts.empty() || counts.size() == fields.size()),
                   where + "FIELDS, SIZE, TYPE and COUNT do not match");
  if (counts.empty()) counts.assign(fields.size(), 1);
  long point_bytes = 0, values_per_point = 0;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    CLUTTEREST_CHECK(sizes[k] == 1 || sizes[k] == 2 || sizes[k] == 4 || sizes[k] == 8,
                     where + "field '" + fields[k] + "' has an invalid SIZE");
    CLUTTEREST_CHECK(types[k] == "F" || types[k] == "I" || types[k] == "U",
                     where + "field '" + fields[k] + "' has an invalid TYPE");
    CLUTTEREST_CHECK(counts[k] >= 1 && counts[k] < (1 << 20), where + "field '" + fields[k] + "' has an invalid COUNT");
    point_bytes += sizes[k] * counts[k];
    values_per_point += counts[k];
  }
  for (const char* axis : {"x", "y", "z"}) {
    CLUTTEREST_CHECK(std::find(fields.begin(), fields.end(), axis) != fields.end(),
                     where + "has no field '" + axis + "'");
  }
  CLUTTEREST_CHECK(points != 0 && width != 0, where + "contains no points");
  CLUTTEREST_CHECK(width > 0 && height > 0 && points > 0 && width * height == points && points < (1L << 32),
                   where + "WIDTH x HEIGHT does not match POINTS");
  std::error_code ec;
  const auto file_size = static_cast<long>(std::filesystem::file_size(path, ec));
  const long body = file_size - static_cast<long>(offset);
  const std::string truncated = where + "holds less data than its header announces (truncated?)";
  if (data == "binary") {
    CLUTTEREST_CHECK(body >= points * point_bytes, truncated);
  } else if (data == "binary_compressed") {
    std::uint32_t sizes_hdr[2] = {0, 0};
    CLUTTEREST_CHECK(body >= 8 && in.read(reinterpret_cast<char*>(sizes_hdr), 8).good(), truncated);
    CLUTTEREST_CHECK(body - 8 >= static_cast<long>(sizes_hdr[0]), truncated);
    CLUTTEREST_CHECK(static_cast<long>(sizes_hdr[1]) == points * point_bytes,
                     where + "compressed data size does not match the header");
  } else if (data == "ascii") {
    long lines = 0;
    while (lines < points && std::getline(in, line)) {
      std::istringstream ss(line);
      long tokens = 0;
      for (std::string t; ss >> t;) ++tokens;
      if (tokens == 0) continue;
      CLUTTEREST_CHECK(tokens == values_per_point, where + "data line " + std::to_string(lines + 1) + " has " +
                                                       std::to_string(tokens) + " values, expected " +
                                                       std::to_string(values_per_point));
      ++lines;
    }
    CLUTTEREST_CHECK(lines == points, truncated);
  } else {
    CLUTTEREST_CHECK(false, where + "unknown DATA type '" + data + "'");
  }
}

// Runs a PCL reader or writer, turning its exceptions into clutterest::Error.
template <class F>
int call_pcl(const std::string& where, F&& f) {
  // PCL prints its own complaints ([pcl::PLYReader] ...) to stderr; ours is the error that
  // names the file and the problem, so PCL is quiet for the call (restored after it).
  struct Quiet {
    ::pcl::console::VERBOSITY_LEVEL saved = ::pcl::console::getVerbosityLevel();
    Quiet() { ::pcl::console::setVerbosityLevel(::pcl::console::L_ALWAYS); }
    ~Quiet() { ::pcl::console::setVerbosityLevel(saved); }
  } quiet;
  try {
    return f();
  } catch (const ::pcl::PCLException& e) {
    throw Error(where + e.what());
  }
}

// Binary PLY through PCL's PLYWriter; ASCII PLY written here, because PCL 1.13's ASCII PLY
// writer ignores its precision argument (6 digits: floats do not read back exactly).
inline void write_ply_file(const std::string& path, const Cloud& cloud, const Scalars* values, const std::string& field,
                           FileEncoding encoding, const char* what) {
  const std::string where = std::string(what) + ": could not write '" + path + "': ";
  if (encoding == FileEncoding::binary) {
    const ::pcl::PCLPointCloud2 blob = cloud_to_blob(cloud, values, field);
    ::pcl::PLYWriter writer;
    const int rc = call_pcl(where, [&] {
      return writer.writeBinary(path, blob, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(),
                                false);  // no camera element
    });
    CLUTTEREST_CHECK(rc >= 0, where + "PCL reported an error");
    return;
  }
  std::ofstream out(path, std::ios::binary);
  CLUTTEREST_CHECK(out.good(), where + "cannot open the file");
  out << "ply\nformat ascii 1.0\ncomment written by clutterest\nelement vertex " << cloud.cols()
      << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (values) out << "property float " << field << "\n";
  out << "end_header\n" << std::setprecision(9);  // 9 significant digits: exact floats
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    out << cloud(0, i) << ' ' << cloud(1, i) << ' ' << cloud(2, i);
    if (values) out << ' ' << (*values)[i];
    out << '\n';
  }
  out.close();
  CLUTTEREST_CHECK(!out.fail(), where + "write failed");
}

}  // namespace detail

}  // namespace clutterest
