#pragma once
// Scripted memory scenarios shared by the core tests (ReferenceRegistration test double) and
// the PCL tests (IcpRegistration, GicpRegistration): the same scenes, the same checks.

#include <catch2/catch.hpp>

#include <map>
#include <utility>
#include <vector>

#include "clutterest/explore/object_memory.hpp"
#include "memory_fixtures.hpp"

namespace memory_test {

constexpr float kDeg = 3.14159265f / 180.0f;

/// Four upright objects of distinct sizes (three boxes, one cylinder) around the table centre.
inline MeshWorld tracking_scene() {
  MeshWorld w;
  w.objects.push_back(Placed::at(make_box(Vec3(0.08f, 0.05f, 0.06f)), -0.12f, 0.05f, 0.3f));
  w.objects.push_back(Placed::at(make_box(Vec3(0.06f, 0.04f, 0.09f)), 0.05f, 0.10f, -0.4f));
  w.objects.push_back(Placed::at(make_box(Vec3(0.10f, 0.07f, 0.035f)), 0.10f, -0.08f, 0.9f));
  w.objects.push_back(Placed::at(make_cylinder(0.033f, 0.10f), -0.05f, -0.12f, 0.0f));
  return w;
}

struct Motion {
  std::size_t object;
  float dx, dy, dyaw;
};

/// Steps 1..4 of the scripted sequence: which objects move, and how (m, m, rad).
inline const std::vector<std::vector<Motion>>& tracking_script() {
  static const std::vector<std::vector<Motion>> s = {
      {{0, 0.07f, 0.01f, 0.25f}},
      {{2, -0.03f, -0.06f, -0.35f}},
      {{1, 0.04f, 0.05f, 0.5f}},
      {{0, 0.0f, -0.08f, -0.15f}, {3, 0.05f, 0.0f, 0.0f}},
  };
  return s;
}

/// The view index of object k (by its mask id) in `views`, or views.size().
inline std::size_t view_of(const MeshWorld& w, const std::vector<PartialView>& views, std::size_t k) {
  for (std::size_t i = 0; i < views.size(); ++i)
    if (views[i].instance == w.id_of(k)) return i;
  return views.size();
}

/// Observes `w` and updates the memory; returns the views.
template <class Reg>
std::vector<PartialView> observe_into(ObjectMemory<Reg>& memory, MeshWorld& w, int step, MemoryUpdate& up) {
  const Observation obs = w.observe();
  std::vector<PartialView> views = partial_views(obs);
  up = memory.update(view_clouds(views), obs, step);
  return views;
}

/// The scripted sequence: identities are kept and every object's motion (moved or not) is
/// recovered to `max_translation` (at the object's centre) and `max_rotation`.
template <class Reg>
void check_tracking_sequence(ObjectMemory<Reg>& memory, float max_translation = 0.002f,
                             float max_rotation = 1.0f * kDeg) {
  MeshWorld w = tracking_scene();
  const std::size_t n = w.objects.size();
  std::map<std::size_t, int> track_of;  // true object -> track id
  float worst_t = 0.0f, worst_r = 0.0f;
  for (int step = 0; step <= static_cast<int>(tracking_script().size()); ++step) {
    std::vector<Pose> truth(n, Pose::Identity());
    if (step > 0) {
      for (const Motion& m : tracking_script()[static_cast<std::size_t>(step - 1)])
        truth[m.object] = w.objects[m.object].move(m.dx, m.dy, m.dyaw);
    }
    MemoryUpdate up;
    const std::vector<PartialView> views = observe_into(memory, w, step, up);
    REQUIRE(views.size() == n);
    REQUIRE(up.views.size() == n);
    CHECK(up.lost.empty());
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t v = view_of(w, views, k);
      REQUIRE(v < n);
      const ViewAssociation& a = up.views[v];
      INFO("step " << step << ", object " << k << ": " << to_string(a.kind) << " " << a.check.reason);
      if (step == 0) {
        CHECK(a.kind == AssociationKind::created);
        track_of[k] = a.track;
        continue;
      }
      CHECK(a.track == track_of[k]);  // identity kept
      REQUIRE(a.kind != AssociationKind::created);
      // Error of the motion where the object was (its centre before the motion).
      const Vec3 before = truth[k].inverse(Eigen::Isometry) * w.objects[k].pose.translation();
      const PoseError e = pose_error(a.check.motion, truth[k], before);
      INFO("translation error " << e.translation * 1000 << " mm, rotation error " << e.rotation / kDeg << " deg");
      CHECK(e.translation <= max_translation);
      worst_t = std::max(worst_t, e.translation);
      if (k != 3) {  // object 3 is a cylinder: its yaw is unobservable
        CHECK(e.rotation <= max_rotation);
        worst_r = std::max(worst_r, e.rotation);
      }
    }
  }
  CHECK(memory.tracks().size() == n);
  WARN("worst motion error: " << worst_t * 1000 << " mm, " << worst_r / kDeg << " deg");
}

/// An object replaced by a different one at the same place (bigger, then smaller): the fitness
/// check rejects the old track for the new view, which starts a new track.
template <class Reg>
void check_wrong_association_rejected(ObjectMemory<Reg>& memory) {
  for (const Vec3& replacement : {Vec3(0.12f, 0.07f, 0.06f), Vec3(0.05f, 0.03f, 0.06f), Vec3(0.08f, 0.05f, 0.035f)}) {
    INFO("replacement " << replacement.transpose());
    memory.clear();
    MeshWorld w = tracking_scene();
    MemoryUpdate up;
    const std::vector<PartialView> v0 = observe_into(memory, w, 0, up);
    const int a_track = up.views[view_of(w, v0, 0)].track;
    // Object 0 (a 8 x 5 x 6 cm box) is replaced by another box at the same place and yaw.
    w.objects[0] = Placed::at(make_box(replacement), -0.12f, 0.05f, 0.3f);
    const std::vector<PartialView> views = observe_into(memory, w, 1, up);
    const ViewAssociation& a = up.views[view_of(w, views, 0)];
    INFO("association " << to_string(a.kind) << ", track " << a.track);
    CHECK(a.kind == AssociationKind::created);
    CHECK(a.track != a_track);
    CHECK(a.rejected >= 1);  // the old track was a candidate and the check said no
    CHECK(std::find(up.lost.begin(), up.lost.end(), a_track) != up.lost.end());
    // The other objects keep their tracks.
    for (std::size_t k = 1; k < w.objects.size(); ++k)
      CHECK(up.views[view_of(w, views, k)].kind == AssociationKind::kept);
  }
}

/// A tall box seen on the left of the camera, then pushed to its right (and turned a little):
/// each view shows the top and the walls facing the camera; the accumulated cloud covers more of
/// the true surface than either view.
template <class Reg>
void check_two_views_cover_more(ObjectMemory<Reg>& memory, double* figures = nullptr) {
  MeshWorld w;
  w.objects.push_back(Placed::at(make_box(Vec3(0.06f, 0.05f, 0.15f)), -0.14f, -0.02f, 0.2f));
  const float d = 0.01f;  // coverage distance, m
  MemoryUpdate up;
  const std::vector<PartialView> v1 = observe_into(memory, w, 0, up);
  REQUIRE(v1.size() == 1);
  const int track = up.views[0].track;
  const TriangleMesh mesh1 = w.objects[0].world_mesh();
  const double c1 = coverage(mesh1, v1[0].points, d);
  w.objects[0].move(0.28f, 0.03f, 0.3f);
  const std::vector<PartialView> v2 = observe_into(memory, w, 1, up);
  REQUIRE(v2.size() == 1);
  INFO(to_string(up.views[0].kind) << " " << up.views[0].check.reason);
  REQUIRE(up.views[0].track == track);
  CHECK(up.views[0].kind == AssociationKind::moved);
  const TriangleMesh mesh2 = w.objects[0].world_mesh();
  const double c2 = coverage(mesh2, v2[0].points, d);
  const Track& t = memory.track(track);
  const double both = coverage(mesh2, t.world_cloud(), d);
  WARN("coverage within " << d * 1000 << " mm: view 1 " << c1 << ", view 2 " << c2 << ", accumulated " << both << " ("
                          << t.model.size() << " points)");
  CHECK(both > std::max(c1, c2) + 0.05);
  CHECK(t.model.size() <= memory.settings.accumulation.max_points);
  if (figures) figures[0] = c1, figures[1] = c2, figures[2] = both;
}

// Runs the scripted tracking sequence through two memories and checks that every view gets the
// same track and association kind in both; returns the registrations of each.
template <class RegA, class RegB>
std::pair<int, int> check_same_associations(ObjectMemory<RegA>& ma, ObjectMemory<RegB>& mb) {
  MeshWorld a = tracking_scene(), b = tracking_scene();
  MemoryUpdate ua, ub;
  int regs_a = 0, regs_b = 0;
  for (std::size_t step = 0; step <= tracking_script().size(); ++step) {
    if (step > 0)
      for (const Motion& m : tracking_script()[step - 1]) {
        a.objects[m.object].move(m.dx, m.dy, m.dyaw);
        b.objects[m.object].move(m.dx, m.dy, m.dyaw);
      }
    observe_into(ma, a, static_cast<int>(step), ua);
    observe_into(mb, b, static_cast<int>(step), ub);
    REQUIRE(ua.views.size() == ub.views.size());
    for (std::size_t v = 0; v < ua.views.size(); ++v) {
      INFO("step " << step << ", view " << v);
      CHECK(ua.views[v].track == ub.views[v].track);
      CHECK(ua.views[v].kind == ub.views[v].kind);
    }
    regs_a += ua.registrations;
    regs_b += ub.registrations;
  }
  return {regs_a, regs_b};
}

/// The case a pre-screen must not get wrong (docs/memory.md, "What a memory episode costs"): a
/// box symmetric under a half turn, pushed across the camera (it is then seen from its other
/// side) and turned a little, next to a second box of another size. Whatever the yaw, pass 2
/// must keep the pushed box's track and recover its motion, up to the box's half-turn symmetry
/// (a half turn about its axis changes no point of its surface). Returns the pass-2 counts.
template <class Reg>
MemoryUpdate check_moved_symmetric_box(ObjectMemory<Reg>& memory, float dyaw, float max_translation,
                                       float max_rotation) {
  memory.clear();
  MeshWorld w;
  w.objects.push_back(Placed::at(make_box(Vec3(0.06f, 0.05f, 0.15f)), -0.14f, -0.02f, 0.2f));
  w.objects.push_back(Placed::at(make_box(Vec3(0.09f, 0.06f, 0.05f)), 0.02f, 0.12f, -0.3f));
  MemoryUpdate up;
  const std::vector<PartialView> v0 = observe_into(memory, w, 0, up);
  const int track = up.views[view_of(w, v0, 0)].track;
  const int other = up.views[view_of(w, v0, 1)].track;
  const Pose start = w.objects[0].pose;
  const Vec3 before = start.translation();
  const Pose truth = w.objects[0].move(0.26f, 0.04f, dyaw);
  const std::vector<PartialView> v1 = observe_into(memory, w, 1, up);
  const ViewAssociation& a = up.views[view_of(w, v1, 0)];
  INFO("turn " << dyaw << ": " << to_string(a.kind) << " " << a.check.reason);
  CHECK(a.track == track);
  CHECK(a.kind == AssociationKind::moved);
  CHECK(up.views[view_of(w, v1, 1)].track == other);
  const Pose half = Pose(Eigen::AngleAxisf(3.14159265f, Vec3::UnitZ()));
  const Pose truth_half = w.objects[0].pose * half * start.inverse(Eigen::Isometry);
  PoseError e = pose_error(a.check.motion, truth, before);
  const PoseError e_half = pose_error(a.check.motion, truth_half, before);
  if (e_half.rotation < e.rotation) e = e_half;
  INFO("motion error " << e.translation * 1000 << " mm, " << e.rotation / kDeg << " deg");
  CHECK(e.translation <= max_translation);
  CHECK(e.rotation <= max_rotation);
  return up;
}

}  // namespace memory_test
