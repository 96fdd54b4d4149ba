// Example 03: your own uncertainty fusion, used to build the top-down uncertainty map.
//
//   custom_fusion
//
// Every completed point carries a shape uncertainty U_shape (how sure the network is that the
// surface is there) and every object one scale uncertainty U_scale (how sure its size is). A
// fusion policy combines them into one value per point; the map projects those onto the table
// and the push strategies read it. The paper's fusion (RadialExpFusion, Eq. (7)) weights the
// scale term by exp(-(r - d) / r), d the point's distance from the object's centre, r its
// radius. This one treats the two as independent errors: the point is wrong if either is, with
// the scale error growing linearly to the rim: U = 1 - (1 - U_shape) (1 - U_scale d / r).

#include <clutterest/estimate/passthrough.hpp>
#include <clutterest/explore/explorer.hpp>
#include <clutterest/explore/scripted_world.hpp>
#include <clutterest/interaction/uncertainty_guided.hpp>

#include <algorithm>
#include <cstdio>

using namespace clutterest;

struct IndependentFusion {
  Scalars fuse(const ShapeEstimate& shape, const ScaleEstimate& scale) const {
    CLUTTEREST_CHECK(shape.uncertainty.size() == shape.points.cols(), "IndependentFusion: one U_shape per point");
    const RadialGeometry g = radial_geometry(shape.points);  // x-y centre and radius, as Eq. (7)
    Scalars out(shape.points.cols());
    for (Eigen::Index i = 0; i < out.size(); ++i) {
      const float d = (shape.points.col(i).head<2>() - g.centre).norm();
      const float rim = g.radius > 0.0f ? d / g.radius : 1.0f;
      out[i] = std::clamp(1.0f - (1.0f - shape.uncertainty[i]) * (1.0f - scale.uncertainty * rim), 0.0f, 1.0f);
    }
    return out;
  }
};
static_assert(UncertaintyFusion<IndependentFusion>);

// The map of one observation built with fusion F (no model: the passthrough estimators give the
// observed points U_shape 0.1, their mirror image 0.6, every object U_scale 0.3).
template <UncertaintyFusion F>
ExplorationStep perceive_with(const Observation& obs) {
  InteractiveExplorer<PassthroughShape, PassthroughScale, F, UncertaintyGuidedPush> ex;
  ExplorationStep step = ex.perceive(obs, 0);
  ex.choose(step, 0);  // the paper's strategy on this map (Eq. (8)-(9))
  return step;
}

int main() {
  // Three points in a row, its centre and two rim points (U_shape 0.1, U_scale 0.3).
  ShapeEstimate row;
  row.points = Cloud::Zero(3, 3);
  row.points(0, 1) = 0.05f, row.points(0, 2) = -0.05f;
  row.uncertainty = Scalars::Constant(3, 0.1f);
  ScaleEstimate scale;
  scale.uncertainty = 0.3f;
  const Scalars a = RadialExpFusion{}.fuse(row, scale), b = IndependentFusion{}.fuse(row, scale);
  std::printf("centre and rim: radial-exp %.4f %.4f, independent %.4f %.4f\n", a[0], a[1], b[0], b[1]);

  // A box, a cylinder and a tall box seen from above; the maps under each fusion.
  ScriptedWorld world({ScriptedObject::box({-0.1f, 0.0f}, {0.05f, 0.08f, 0.04f}, 0.3f),
                       ScriptedObject::cylinder({0.05f, 0.05f}, 0.06f, 0.1f),
                       ScriptedObject::box({0.1f, -0.1f}, {0.03f, 0.03f, 0.15f})});
  const Observation obs = world.observe();
  const ExplorationStep paper = perceive_with<RadialExpFusion>(obs), ours = perceive_with<IndependentFusion>(obs);
  for (std::size_t k = 0; k < paper.estimates.size(); ++k) {
    const ObjectFootprint &p = paper.uncertainty.objects[k], &o = ours.uncertainty.objects[k];
    std::printf("object %zu: %zu map pixels; mean radial-exp %.4f, independent %.4f; max %.4f, %.4f\n", k,
                p.pixels.size(), p.mean, o.mean, p.max, o.max);
  }
  std::printf("first push target: radial-exp object %d, independent object %d\n", paper.push ? paper.push->object : -1,
              ours.push ? ours.push->object : -1);
  return 0;
}
