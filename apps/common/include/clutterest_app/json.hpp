#pragma once
// JSON helpers for programs (nlohmann-json): reading files with clear errors, the camera
// (intrinsics + camera_to_world pose), pushes and small vectors.
//
// Camera JSON:
//   {"width": 640, "height": 640, "fx": 600, "fy": 600, "cx": 319.5, "cy": 319.5,
//    "camera_to_world": [[r00, r01, r02, tx], [r10, r11, r12, ty], [r20, r21, r22, tz], [0, 0, 0, 1]]}
// The intrinsics may also sit in an "intrinsics" object; camera_to_world may be 16 numbers in
// row-major order, or {"translation": [x, y, z], "rotation": [[...], [...], [...]]}.

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "clutterest/core/error.hpp"
#include "clutterest/core/types.hpp"
#include "clutterest/interaction/push.hpp"
#include "clutterest/sensing/camera.hpp"

namespace clutterest_app {

using nlohmann::json;

/// Parses a JSON file; throws clutterest::Error naming the file and the parse problem.
inline json read_json_file(const std::string& path) {
  std::ifstream in(path);
  CLUTTEREST_CHECK(in.good(), "cannot open JSON file '" + path + "'");
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw clutterest::Error("cannot parse JSON file '" + path + "': " + e.what());
  }
}

/// j[key] as a finite number; `where` names the object in the error.
inline double get_number(const json& j, const std::string& key, const std::string& where) {
  CLUTTEREST_CHECK(j.is_object() && j.contains(key), where + ": missing \"" + key + "\"");
  const json& v = j.at(key);
  CLUTTEREST_CHECK(v.is_number(), where + ": \"" + key + "\" must be a number");
  const double x = v.get<double>();
  CLUTTEREST_CHECK(std::isfinite(x), where + ": \"" + key + "\" must be finite");
  return x;
}

inline int get_int(const json& j, const std::string& key, const std::string& where) {
  CLUTTEREST_CHECK(j.is_object() && j.contains(key), where + ": missing \"" + key + "\"");
  CLUTTEREST_CHECK(j.at(key).is_number_integer(), where + ": \"" + key + "\" must be an integer");
  return j.at(key).get<int>();
}

/// A finite number, or null (JSON has no NaN).
inline json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

inline json to_json(const clutterest::Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

inline clutterest::Vec3 vec3_from_json(const json& j, const std::string& where) {
  CLUTTEREST_CHECK(j.is_array() && j.size() == 3, where + " must be an array of 3 numbers");
  clutterest::Vec3 v;
  for (int i = 0; i < 3; ++i) {
    CLUTTEREST_CHECK(j[static_cast<std::size_t>(i)].is_number(), where + " must hold numbers");
    v[i] = j[static_cast<std::size_t>(i)].get<float>();
  }
  CLUTTEREST_CHECK(v.allFinite(), where + " must be finite");
  return v;
}

/// A 4 x 4 (nested or flat row-major) or {translation, rotation} pose; the rotation must be
/// orthonormal with determinant +1 (to 1e-3).
inline clutterest::Pose pose_from_json(const json& j, const std::string& where) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  if (j.is_object()) {
    CLUTTEREST_CHECK(j.contains("translation") && j.contains("rotation"),
                     where + ": needs \"translation\" and \"rotation\"");
    m.block<3, 1>(0, 3) = vec3_from_json(j.at("translation"), where + ".translation");
    const json& r = j.at("rotation");
    CLUTTEREST_CHECK(r.is_array() && r.size() == 3, where + ".rotation must be 3 rows of 3");
    for (int i = 0; i < 3; ++i) {
      m.block<1, 3>(i, 0) = vec3_from_json(r[static_cast<std::size_t>(i)], where + ".rotation row").transpose();
    }
  } else if (j.is_array() && j.size() == 16) {
    for (int k = 0; k < 16; ++k) {
      CLUTTEREST_CHECK(j[static_cast<std::size_t>(k)].is_number(), where + " must hold numbers");
      m(k / 4, k % 4) = j[static_cast<std::size_t>(k)].get<float>();
    }
  } else if (j.is_array() && j.size() == 4) {
    for (int r = 0; r < 4; ++r) {
      const json& row = j[static_cast<std::size_t>(r)];
      CLUTTEREST_CHECK(row.is_array() && row.size() == 4, where + " must be 4 rows of 4 numbers");
      for (int c = 0; c < 4; ++c) {
        CLUTTEREST_CHECK(row[static_cast<std::size_t>(c)].is_number(), where + " must hold numbers");
        m(r, c) = row[static_cast<std::size_t>(c)].get<float>();
      }
    }
  } else {
    throw clutterest::Error(where + " must be a 4 x 4 matrix, 16 numbers or {translation, rotation}");
  }
  CLUTTEREST_CHECK(m.allFinite(), where + " must be finite");
  CLUTTEREST_CHECK((m.row(3) - Eigen::RowVector4f(0, 0, 0, 1)).norm() < 1e-6f,
                   where + ": last row must be [0, 0, 0, 1]");
  const clutterest::Mat3 r = m.block<3, 3>(0, 0);
  CLUTTEREST_CHECK(
      (r.transpose() * r - clutterest::Mat3::Identity()).norm() < 1e-3f && std::abs(r.determinant() - 1.0f) < 1e-3f,
      where + ": rotation is not orthonormal with determinant +1");
  clutterest::Pose p = clutterest::Pose::Identity();
  p.linear() = r;
  p.translation() = m.block<3, 1>(0, 3);
  return p;
}

inline json to_json(const clutterest::Pose& p) {
  json rows = json::array();
  const Eigen::Matrix4f m = p.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2), m(r, 3)}));
  return rows;
}

/// Camera from JSON (see the file comment); validated.
inline clutterest::Camera camera_from_json(const json& j, const std::string& where = "camera") {
  CLUTTEREST_CHECK(j.is_object(), where + " must be a JSON object");
  const json& k = j.contains("intrinsics") ? j.at("intrinsics") : j;
  clutterest::Camera c;
  c.intrinsics.width = get_int(k, "width", where);
  c.intrinsics.height = get_int(k, "height", where);
  c.intrinsics.fx = static_cast<float>(get_number(k, "fx", where));
  c.intrinsics.fy = static_cast<float>(get_number(k, "fy", where));
  c.intrinsics.cx = static_cast<float>(get_number(k, "cx", where));
  c.intrinsics.cy = static_cast<float>(get_number(k, "cy", where));
  CLUTTEREST_CHECK(j.contains("camera_to_world"), where + ": missing \"camera_to_world\"");
  c.camera_to_world = pose_from_json(j.at("camera_to_world"), where + ".camera_to_world");
  c.validate();
  return c;
}

inline json to_json(const clutterest::Camera& c) {
  const auto& k = c.intrinsics;
  return json{{"width", k.width},
              {"height", k.height},
              {"fx", k.fx},
              {"fy", k.fy},
              {"cx", k.cx},
              {"cy", k.cy},
              {"camera_to_world", to_json(c.camera_to_world)}};
}

inline json to_json(const clutterest::Push& p) {
  return json{{"start", to_json(p.start)},
              {"direction", to_json(p.direction)},
              {"distance", p.distance},
              {"end", to_json(p.end())},
              {"object", p.object}};
}

inline clutterest::Push push_from_json(const json& j, const std::string& where = "push") {
  CLUTTEREST_CHECK(j.is_object(), where + " must be a JSON object");
  clutterest::Push p;
  CLUTTEREST_CHECK(j.contains("start") && j.contains("direction"), where + ": needs \"start\" and \"direction\"");
  p.start = vec3_from_json(j.at("start"), where + ".start");
  p.direction = vec3_from_json(j.at("direction"), where + ".direction");
  p.distance = static_cast<float>(get_number(j, "distance", where));
  if (j.contains("object")) p.object = get_int(j, "object", where);
  clutterest::check_push(p);
  return p;
}

}  // namespace clutterest_app
