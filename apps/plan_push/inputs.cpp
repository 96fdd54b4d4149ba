#include "inputs.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "clutterest_app/obj_loader.hpp"
#include "clutterest_app/png.hpp"

namespace plan_push {

using namespace clutterest;
using namespace clutterest_app;

int given_id(const std::vector<int>& given_of, int id) {
  if (given_of.empty()) return id;
  return id >= 0 && static_cast<std::size_t>(id) < given_of.size() ? given_of[static_cast<std::size_t>(id)] : 0;
}

Observation read_observation(const Options& o) {
  Observation obs;
  obs.camera = camera_from_json(read_json_file(o.camera), "camera file '" + o.camera + "'");
  const GrayPng depth = read_png_gray(o.depth);
  CLUTTEREST_CHECK(depth.bits == 16 && depth.channels == 1,
                   "depth image '" + o.depth + "' must be a 16-bit greyscale PNG (millimetres), got " +
                       std::to_string(depth.bits) + "-bit with " + std::to_string(depth.channels) + " channel(s)");
  const auto& k = obs.camera.intrinsics;
  CLUTTEREST_CHECK(depth.image.width == k.width && depth.image.height == k.height,
                   "depth image '" + o.depth + "' is " + std::to_string(depth.image.width) + " x " +
                       std::to_string(depth.image.height) + " but the camera is " + std::to_string(k.width) + " x " +
                       std::to_string(k.height));
  obs.depth = DepthImage(k.width, k.height, 0.0f);
  std::size_t valid = 0;
  for (std::size_t i = 0; i < obs.depth.data.size(); ++i) {
    const std::uint16_t d = depth.image.data[i];
    obs.depth.data[i] = static_cast<float>(d * o.depth_scale);
    valid += d > 0 ? 1 : 0;
  }
  CLUTTEREST_CHECK(valid > 0, "depth image '" + o.depth + "' has no valid (non-zero) pixels");
  obs.mask = InstanceMask(k.width, k.height, 0);  // no --mask: --masks auto segments the depth
  if (o.mask.empty()) return obs;
  const GrayPng mask = read_png_gray(o.mask);
  CLUTTEREST_CHECK(mask.channels == 1, "instance mask '" + o.mask +
                                           "' must be a greyscale PNG (one id per pixel), got " +
                                           std::to_string(mask.channels) + " channels");
  CLUTTEREST_CHECK(mask.image.width == depth.image.width && mask.image.height == depth.image.height,
                   "instance mask '" + o.mask + "' is " + std::to_string(mask.image.width) + " x " +
                       std::to_string(mask.image.height) + " but the depth image is " +
                       std::to_string(depth.image.width) + " x " + std::to_string(depth.image.height));
  obs.mask = mask.image;
  return obs;
}

json object_summary(const ExplorationStep& rec) {
  json objs = json::array();
  for (std::size_t k = 0; k < rec.estimates.size(); ++k) {
    const ObjectEstimate& e = rec.estimates[k];
    objs.push_back({{"index", k},
                    {"instance", e.instance},
                    {"partial_points", e.partial.cols()},
                    {"completed_points", e.shape.points.cols()},
                    {"accepted_proposals", e.shape.accepted},
                    {"estimator_fallback", e.shape.fallback},
                    {"centroid", to_json(e.frame.centroid)},
                    {"yaw", e.frame.yaw},
                    {"scale_factors", to_json(e.scale.factors)},
                    {"scale_uncertainty", e.scale.uncertainty},
                    {"mean_uncertainty", rec.object_uncertainty[k]},
                    {"footprint_pixels", rec.uncertainty.objects[k].pixels.size()},
                    {"cloud", "completed_" + std::to_string(e.instance) + ".ply"}});
  }
  return objs;
}

Truth read_truth(const std::string& path) {
  const json j = read_json_file(path);
  const std::string where = "truth file '" + path + "'";
  CLUTTEREST_CHECK(j.is_object() && j.contains("objects") && j.at("objects").is_array() && !j.at("objects").empty(),
                   where + " must be an object with a non-empty array \"objects\"");
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  Truth t;
  for (std::size_t i = 0; i < j.at("objects").size(); ++i) {
    const json& o = j.at("objects")[i];
    const std::string at = where + ", object " + std::to_string(i);
    CLUTTEREST_CHECK(o.is_object(), at + " is not an object");
    const int instance = get_int(o, "instance", at);
    CLUTTEREST_CHECK(instance > 0, at + ": instance must be a mask id > 0, got " + std::to_string(instance));
    CLUTTEREST_CHECK(std::find(t.instances.begin(), t.instances.end(), instance) == t.instances.end(),
                     at + ": instance " + std::to_string(instance) + " is listed twice");
    CLUTTEREST_CHECK(o.contains("mesh") && o.at("mesh").is_string(), at + " needs a \"mesh\" path (.obj)");
    std::filesystem::path mesh = o.at("mesh").get<std::string>();
    if (mesh.is_relative()) mesh = base / mesh;
    t.instances.push_back(instance);
    t.meshes.push_back(read_obj_triangles(mesh.string()));
    t.poses.push_back(o.contains("pose") ? pose_from_json(o.at("pose"), at + ", pose") : Pose::Identity());
  }
  return t;
}

json score_against(const Truth& t, const ExplorationStep& rec, const Options& o, const std::vector<int>& given_of) {
  ScoringSettings s;
  s.points = o.truth_points;
  s.seed = derive_seed(o.seed, 1000);
  s.threads = std::max(1, o.threads);
  const SceneScorer scorer(t.meshes, s);
  std::vector<const Cloud*> est(t.meshes.size(), nullptr);
  for (std::size_t k = 0; k < t.meshes.size(); ++k)
    for (const ObjectEstimate& e : rec.estimates)
      if (given_id(given_of, e.instance) == t.instances[k])
        est[k] = e.shape.points.cols() > 0 ? &e.shape.points : &e.partial;
  std::vector<const Cloud*> unmatched;  // estimates of no listed object: still part of the scene
  for (const ObjectEstimate& e : rec.estimates)
    if (std::find(t.instances.begin(), t.instances.end(), given_id(given_of, e.instance)) == t.instances.end())
      unmatched.push_back(e.shape.points.cols() > 0 ? &e.shape.points : &e.partial);
  const StepScore sc = scorer.score(est, t.poses, std::vector<std::uint8_t>(t.meshes.size(), 0), nullptr, unmatched);
  json objs = json::array();
  double cd = 0.0, cd_sq = 0.0, floor = 0.0;
  for (std::size_t k = 0; k < t.meshes.size(); ++k) {
    const double f = oracle_floor(t.meshes[k], s.points, derive_seed(o.seed, 3000 + k), s.threads).mean;
    objs.push_back({{"instance", t.instances[k]},
                    {"state", to_string(sc.objects[k].state)},
                    {"cd", sc.objects[k].cd},
                    {"cd_sq", sc.objects[k].cd_sq},
                    {"floor", f}});
    cd += sc.objects[k].cd;
    cd_sq += sc.objects[k].cd_sq;
    floor += f;
  }
  const double n = static_cast<double>(t.meshes.size());
  return {{"objects", objs},
          {"cd_mean", cd / n},
          {"cd_sq_mean", cd_sq / n},
          {"floor_mean", floor / n},
          {"scene_cd", number_or_null(sc.scene_cd)},
          {"points", s.points},
          {"units", "metres (cd), square metres (cd_sq)"}};
}

}  // namespace plan_push
