// BulletWorld::observe: the top-down RGB-D frame through the core rasteriser.

#include <utility>

#include "clutterest/core/random.hpp"
#include "clutterest/sensing/rasterizer.hpp"
#include "clutterest/sensing/sensor_model.hpp"
#include "world_impl.hpp"

namespace clutterest::bullet {

using namespace detail;

Observation BulletWorld::Impl::observe() {
  if (arm && arm_in_view()) move_home();
  std::vector<TriangleMesh> meshes;
  std::vector<Rgb> colors;
  std::vector<std::uint16_t> ids;  // mesh k -> mask id (object index + 1)
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].off_table) continue;
    meshes.push_back(transformed(objects[i].model.mesh, object_pose(static_cast<int>(i))));
    colors.push_back(instance_color(i));  // by object index: stable across frames
    ids.push_back(static_cast<std::uint16_t>(i + 1));
  }
  for (const TriangleMesh& w : wall_meshes) {  // kept bin walls: seen, but no object (id 0)
    meshes.push_back(w);
    colors.push_back(Rgb{150, 150, 150});
    ids.push_back(0);
  }
  RenderSettings rs;
  rs.render_table = true;  // the table top (id 0, depth = camera height)
  rs.table_half_extent = settings.workspace_half;
  RenderedFrame frame = render(settings.camera, meshes, colors, rs);
  Observation obs;
  obs.camera = settings.camera;
  obs.depth = std::move(frame.depth);
  obs.color = std::move(frame.color);
  obs.mask = std::move(frame.mask);
  for (auto& m : obs.mask.data) {
    if (m > 0) m = ids[m - 1u];
  }
  if (!settings.sensor.is_exact()) {
    const std::uint64_t s = derive_seed(derive_seed(derive_seed(settings.noise_seed, scene_seed), frames), 1);
    obs.depth = apply_sensor(obs.depth, settings.camera, settings.sensor, s);
  }
  if (settings.depth_noise > 0.0f)
    add_depth_noise(obs.depth, settings.depth_noise, derive_seed(settings.noise_seed, frames));
  ++frames;
  return obs;
}

SensorModel sensor_by_name(const std::string& name) {
  if (name == "exact") return SensorModel::exact();
  if (name == "realistic") return SensorModel::realsense_d435();
  throw Error("unknown sensor '" + name + "' (expected exact or realistic)");
}

}  // namespace clutterest::bullet
