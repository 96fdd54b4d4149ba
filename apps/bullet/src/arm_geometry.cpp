// BulletWorld: the arm's view checks and home choice (the IK path planning: ur5_reach.cpp).

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "world_impl.hpp"

namespace clutterest::bullet {

using namespace detail;

namespace {

bool point_in_view(const Camera& cam, const Eigen::Vector3d& p, double radius) {
  const Vec3 pc = cam.camera_to_world.inverse(Eigen::Isometry) * p.cast<float>();
  if (pc.z() + radius <= 0.0) return false;  // behind the camera
  const float z = std::max(pc.z(), 1e-3f);
  const auto& k = cam.intrinsics;
  const double ru = k.fx * radius / z, rv = k.fy * radius / z;
  const double u = k.fx * pc.x() / z + k.cx, v = k.fy * pc.y() / z + k.cy;
  return u > -0.5 - ru && u < k.width - 0.5 + ru && v > -0.5 - rv && v < k.height - 0.5 + rv;
}

}  // namespace

/// World capsules of the arm at joints q from the DH model (used before the arm moves there).
std::vector<LinkSegment> BulletWorld::Impl::fk_segments(const Joints& q) const {
  const auto f = kin.frames(q);
  const DhTable& dh = kin.settings.dh;
  const Ur5Settings& a = settings.arm;
  std::vector<LinkSegment> out;
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  const double radii[6] = {0.060, 0.054, 0.045, 0.040, 0.040, 0.0375};
  for (int k = 0; k < 6; ++k) {
    const Pose3d jk = a.base * f[k] * Eigen::AngleAxisd(q[k], Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d end(dh.a[k], 0, dh.d[k]);
    out.push_back({jk * o, jk * end, radii[k]});
  }
  const Pose3d fl = a.base * f[6];
  out.push_back({fl.translation(), fl * Eigen::Vector3d(0, 0, a.tool_length), a.tool_width * 0.7072});
  return out;
}

bool BulletWorld::Impl::segments_in_view(const std::vector<LinkSegment>& segs) const {
  for (const LinkSegment& s : segs) {
    for (int t = 0; t <= 10; ++t) {
      const Eigen::Vector3d p = s.p0 + (s.p1 - s.p0) * (t / 10.0);
      if (point_in_view(settings.camera, p, s.radius)) return true;
    }
  }
  return false;
}

/// Home: the IK solution for Ur5Settings::home_tip with the whole arm out of the camera's
/// view, elbow highest.
Joints BulletWorld::Impl::choose_home() const {
  const Pose3d target = reach.to_base(reach.flange_for_tip(settings.arm.home_tip));
  const std::vector<Joints> sols = kin.inverse_all(target, 0.0);
  CLUTTEREST_CHECK(!sols.empty(), "Ur5Settings::home_tip " + fmt(settings.arm.home_tip) + " is out of reach");
  double best = -std::numeric_limits<double>::infinity();
  Joints home_q = sols.front();
  bool found = false;
  for (const Joints& q : sols) {
    if (!kin.within_limits(q) || segments_in_view(fk_segments(q))) continue;
    const double score = reach.elbow_height(q);
    if (score > best) {
      best = score;
      home_q = q;
      found = true;
    }
  }
  CLUTTEREST_CHECK(found, "Ur5Settings::home_tip " + fmt(settings.arm.home_tip) +
                              ": every arm configuration there is inside the camera's view");
  return home_q;
}

bool BulletWorld::Impl::arm_in_view() const { return arm && segments_in_view(arm->world_segments()); }

}  // namespace clutterest::bullet
