#pragma once
// PLY and PCD files of clouds through PCL's readers and writers. PCL adapter: link
// clutterest::pcl. Every read validates the file (missing, empty, unparsable, without x/y/z,
// without points, with NaN or infinite points) and throws clutterest::Error naming the file and
// the problem.
// The implementation (PCL's blobs, the PCD header checks) is in pcl/detail/.

#include <string>

#include "clutterest/core/types.hpp"
#include "clutterest/pcl/detail/io_impl.hpp"
#include "clutterest/pcl/detail/io_types.hpp"

namespace clutterest {

/// Reads the x, y, z of every vertex of a PLY file (ASCII or binary; float, double or integer
/// properties).
inline Cloud read_ply(const std::string& path) {
  detail::check_readable_file(path, "read_ply");
  ::pcl::PCLPointCloud2 blob;
  ::pcl::PLYReader reader;
  CLUTTEREST_CHECK(detail::call_pcl("read_ply: '" + path + "': ", [&] { return reader.read(path, blob); }) >= 0,
                   "read_ply: '" + path + "': not a valid PLY file (PCL could not parse it)");
  return detail::blob_to_cloud(blob, path, "read_ply", "").points;
}

/// Reads a PLY file's points and its per-vertex property `field` (e.g. "uncertainty").
inline CloudWithScalars read_ply_with_scalars(const std::string& path, const std::string& field = "uncertainty") {
  CLUTTEREST_CHECK(detail::is_valid_field_name(field), "read_ply_with_scalars: invalid field name '" + field + "'");
  detail::check_readable_file(path, "read_ply_with_scalars");
  ::pcl::PCLPointCloud2 blob;
  ::pcl::PLYReader reader;
  CLUTTEREST_CHECK(
      detail::call_pcl("read_ply_with_scalars: '" + path + "': ", [&] { return reader.read(path, blob); }) >= 0,
      "read_ply_with_scalars: '" + path + "': not a valid PLY file (PCL could not parse it)");
  return detail::blob_to_cloud(blob, path, "read_ply_with_scalars", field);
}

/// Reads the x, y, z of every point of a PCD file (ASCII, binary or binary_compressed).
inline Cloud read_pcd(const std::string& path) {
  detail::check_readable_file(path, "read_pcd");
  detail::check_pcd_file(path, "read_pcd");
  ::pcl::PCLPointCloud2 blob;
  ::pcl::PCDReader reader;
  CLUTTEREST_CHECK(detail::call_pcl("read_pcd: '" + path + "': ", [&] { return reader.read(path, blob); }) >= 0,
                   "read_pcd: '" + path + "': not a valid PCD file (PCL could not parse it)");
  return detail::blob_to_cloud(blob, path, "read_pcd", "").points;
}

/// Reads a .ply or .pcd file (by extension, case-insensitive).
inline Cloud read_cloud(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (ext == ".ply") return read_ply(path);
  if (ext == ".pcd") return read_pcd(path);
  CLUTTEREST_CHECK(false, "read_cloud: '" + path + "': unknown extension (expected .ply or .pcd)");
  return {};
}

/// Writes the points (non-empty, finite) as PLY vertices with float properties x, y, z.
inline void write_ply(const std::string& path, const Cloud& cloud, FileEncoding encoding = FileEncoding::binary) {
  detail::check_writable(cloud, path, "write_ply");
  detail::write_ply_file(path, cloud, nullptr, "", encoding, "write_ply");
}

/// Writes the points and one float per point as the PLY vertex property `field` (a name of
/// letters, digits and '_'; not x, y or z). The values must be finite.
inline void write_ply_with_scalars(const std::string& path, const Cloud& cloud, const Scalars& values,
                                   const std::string& field = "uncertainty",
                                   FileEncoding encoding = FileEncoding::binary) {
  detail::check_writable(cloud, path, "write_ply_with_scalars");
  CLUTTEREST_CHECK(values.size() == cloud.cols(), "write_ply_with_scalars: " + std::to_string(values.size()) +
                                                      " values for " + std::to_string(cloud.cols()) + " points");
  CLUTTEREST_CHECK(values.allFinite(), "write_ply_with_scalars: values contain NaN or infinity");
  CLUTTEREST_CHECK(detail::is_valid_field_name(field), "write_ply_with_scalars: invalid field name '" + field + "'");
  detail::write_ply_file(path, cloud, &values, field, encoding, "write_ply_with_scalars");
}

/// Writes the points (non-empty, finite) as a PCD file with float fields x, y, z.
inline void write_pcd(const std::string& path, const Cloud& cloud, FileEncoding encoding = FileEncoding::binary) {
  detail::check_writable(cloud, path, "write_pcd");
  const ::pcl::PCLPointCloud2 blob = detail::cloud_to_blob(cloud, nullptr, "");
  ::pcl::PCDWriter writer;
  const std::string where = "write_pcd: could not write '" + path + "': ";
  const int rc = detail::call_pcl(where, [&] {
    return encoding == FileEncoding::binary
               ? writer.writeBinary(path, blob)
               : writer.writeASCII(path, blob, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(),
                                   9);  // 9 digits: exact floats
  });
  CLUTTEREST_CHECK(rc >= 0, where + "PCL reported an error");
}

}  // namespace clutterest
