#pragma once
// External object meshes (Wavefront .obj, via Debian's tinyobjloader) as ObjectModels.
//
// Convention (docs/objects.md): coordinates in metres, z up, the object in the pose it should
// rest in (no re-orientation is done). The mesh is re-centred on its bounding-box centre. Faces
// are used as given (polygons are fanned into triangles; normals and texture coordinates are
// ignored; vertices are shared by index, so a watertight export stays watertight). A watertight
// mesh with inward faces is flipped. Mass = density * volume, the volume being the mesh's own
// when it is watertight and its convex hull's otherwise. Convex parts: the files
// `<name>_part<N>.obj` next to `<name>.obj` (each replaced by its convex hull and moved with the
// mesh), else the mesh's convex hull. Malformed, missing or empty files throw clutterest::Error
// naming the file.

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/geometry/convex_hull.hpp"
#include "clutterest/geometry/mesh.hpp"
#include "clutterest/geometry/mesh_topology.hpp"
#include "clutterest/objects/object_model.hpp"

namespace clutterest {

namespace detail {

/// The triangles of an .obj file (all shapes merged, unreferenced vertices dropped), as read.
inline TriangleMesh read_obj_mesh(const std::string& path) {
  CLUTTEREST_CHECK(std::filesystem::is_regular_file(path), "no such file");
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  const bool ok = reader.ParseFromFile(path, config);
  CLUTTEREST_CHECK(ok,
                   "not a valid .obj file: " + (reader.Error().empty() ? std::string("parse error") : reader.Error()));
  const auto& positions = reader.GetAttrib().vertices;
  const long nv = static_cast<long>(positions.size() / 3);
  std::vector<int> remap(static_cast<std::size_t>(nv), -1);
  std::vector<int> used;
  std::vector<Eigen::Vector3i> tris;
  for (const auto& shape : reader.GetShapes()) {
    std::size_t offset = 0;
    for (const unsigned char fv : shape.mesh.num_face_vertices) {
      CLUTTEREST_CHECK(fv >= 3, "a face has fewer than 3 vertices");
      // Fan polygons that tinyobjloader left untriangulated.
      for (unsigned k = 1; k + 1 < fv; ++k) {
        Eigen::Vector3i t;
        const unsigned corner[3] = {0, k, k + 1};
        for (int c = 0; c < 3; ++c) {
          const int vi = shape.mesh.indices[offset + corner[c]].vertex_index;
          CLUTTEREST_CHECK(vi >= 0 && vi < nv, "face vertex index " + std::to_string(vi + 1) + " is outside the " +
                                                   std::to_string(nv) + " vertices");
          if (remap[static_cast<std::size_t>(vi)] < 0) {
            remap[static_cast<std::size_t>(vi)] = static_cast<int>(used.size());
            used.push_back(vi);
          }
          t[c] = remap[static_cast<std::size_t>(vi)];
        }
        tris.push_back(t);
      }
      offset += fv;
    }
  }
  CLUTTEREST_CHECK(!tris.empty(), "no faces");
  TriangleMesh mesh;
  mesh.vertices.resize(3, static_cast<Eigen::Index>(used.size()));
  for (std::size_t i = 0; i < used.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      mesh.vertices(k, static_cast<Eigen::Index>(i)) =
          static_cast<float>(positions[3 * static_cast<std::size_t>(used[i]) + static_cast<std::size_t>(k)]);
    }
  }
  mesh.faces.resize(3, static_cast<Eigen::Index>(tris.size()));
  for (std::size_t f = 0; f < tris.size(); ++f) mesh.faces.col(static_cast<Eigen::Index>(f)) = tris[f];
  CLUTTEREST_CHECK(mesh.vertices.allFinite(), "NaN or infinite vertex coordinates");
  check_mesh(mesh, "mesh");
  return mesh;
}

/// `<stem>_part<N>.obj` files beside `path`, ordered by N.
inline std::vector<std::filesystem::path> obj_part_files(const std::filesystem::path& path) {
  std::vector<std::pair<long, std::filesystem::path>> parts;
  const std::string prefix = path.stem().string() + "_part";
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".obj") continue;
    const std::string stem = entry.path().stem().string();
    if (stem.size() <= prefix.size() || stem.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = stem.substr(prefix.size());
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    parts.emplace_back(std::stol(digits), entry.path());
  }
  std::sort(parts.begin(), parts.end());
  std::vector<std::filesystem::path> out;
  for (auto& p : parts) out.push_back(std::move(p.second));
  return out;
}

/// True for file names of the form `<name>_part<N>.obj`.
inline bool is_obj_part_file(const std::filesystem::path& path) {
  const std::string stem = path.stem().string();
  const std::size_t at = stem.rfind("_part");
  if (at == std::string::npos || at + 5 == stem.size()) return false;
  return std::all_of(stem.begin() + static_cast<std::ptrdiff_t>(at + 5), stem.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace detail

/// The triangles of an .obj file exactly as written (no re-centring, no flipping): a true surface
/// already posed in the world frame, say. Throws clutterest::Error naming the file.
inline TriangleMesh read_obj_triangles(const std::string& path) {
  try {
    return detail::read_obj_mesh(path);
  } catch (const Error& e) {
    throw Error("read_obj_triangles: " + path + ": " + e.what());
  }
}

/// Loads one .obj file as an ObjectModel (name = file stem, category "external"); see the
/// convention at the top of this header. Throws clutterest::Error naming the file.
inline ObjectModel load_obj(const std::string& path, float density = 500.0f) {
  CLUTTEREST_CHECK(std::isfinite(density) && density > 0.0f,
                   "load_obj: density must be positive, got " + std::to_string(density));
  try {
    ObjectModel o;
    o.name = std::filesystem::path(path).stem().string();
    o.category = "external";
    o.mesh = detail::read_obj_mesh(path);
    const bool watertight = is_watertight(o.mesh);
    if (watertight && signed_volume(o.mesh) < 0.0) o.mesh = flipped(o.mesh);
    const TriangleMesh hull = convex_hull(o.mesh);
    const double hull_volume = signed_volume(hull);
    const double volume = watertight ? signed_volume(o.mesh) : hull_volume;
    CLUTTEREST_CHECK(volume > 0.0, "the mesh encloses no volume");
    o.mass = static_cast<float>(density * volume);
    o.concave = watertight && hull_volume > 1.05 * volume;
    const Vec3 centre = bounds(o.mesh).center();
    o.mesh = translated(o.mesh, -centre);
    for (const auto& part_path : detail::obj_part_files(path)) {
      try {
        o.convex_parts.push_back(translated(convex_hull(detail::read_obj_mesh(part_path.string())), -centre));
      } catch (const Error& e) {
        throw Error("part " + part_path.string() + ": " + e.what());
      }
    }
    if (o.convex_parts.empty()) o.convex_parts.push_back(translated(hull, -centre));
    return o;
  } catch (const Error& e) {
    throw Error("load_obj: " + path + ": " + e.what());
  }
}

/// Loads every `*.obj` in `dir` (except `<name>_part<N>.obj` part files), sorted by file name.
/// Throws clutterest::Error when `dir` is not a directory, holds no .obj, or a file fails.
inline std::vector<ObjectModel> load_object_directory(const std::string& dir, float density = 500.0f) {
  CLUTTEREST_CHECK(std::filesystem::is_directory(dir), "load_object_directory: " + dir + " is not a directory");
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".obj" && !detail::is_obj_part_file(entry.path())) {
      files.push_back(entry.path());
    }
  }
  CLUTTEREST_CHECK(!files.empty(), "load_object_directory: no .obj files in " + dir);
  std::sort(files.begin(), files.end());
  std::vector<ObjectModel> objects;
  for (const auto& f : files) objects.push_back(load_obj(f.string(), density));
  return objects;
}

}  // namespace clutterest
