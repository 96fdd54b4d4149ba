#include "clutterest/estimate/prism_guided.hpp"

#include <catch2/catch.hpp>

#include <utility>

#include "clutterest/geometry/chamfer.hpp"
#include "clutterest/geometry/mesh_distance.hpp"
#include "clutterest/geometry/sampling.hpp"
#include "clutterest/implicit/analytic.hpp"
#include "clutterest/objects/catalogue.hpp"
#include "clutterest/train/examples.hpp"
#include "clutterest/train/views.hpp"

using namespace clutterest;

namespace {

View box_view(std::uint64_t seed, int neighbors = 0) {
  const auto objects = ycb_catalogue();
  ViewSettings s;
  s.min_neighbors = s.max_neighbors = neighbors;
  const int box = static_cast<int>(&find_object(objects, "potted_meat_can") - objects.data());
  return sample_view(objects, s, seed, box);
}

// The true box of view `v` in the estimator's un-scaled frame as an analytic field of width
// `sigma`, and the true scale factors.
std::pair<BoxImplicit, Vec3> exact_box_field(const View& v, const ObjectFrame& frame, float sigma) {
  const nn::Normalization n = normalize_object(v.partial, frame, {}).normalization;
  const Vec3 alpha = true_scale_factors(v.mesh, frame, n);
  const Cloud q = alpha.cwiseInverse().asDiagonal() * n.normalize(transform(frame.to_object(), v.mesh.vertices));
  BoxImplicit box;
  box.sdf.center = 0.5f * (q.rowwise().maxCoeff() + q.rowwise().minCoeff());
  box.sdf.half_extents = 0.5f * (q.rowwise().maxCoeff() - q.rowwise().minCoeff());
  box.sigma = sigma;
  return {box, alpha};
}

// A view of the box, its exact field and the true scale: what the paper's readings are tested on.
struct TrueBoxCase {
  View v;
  ObjectFrame frame;
  BoxImplicit box;
  ScaleEstimate scale;
};
TrueBoxCase true_box_case(std::uint64_t seed) {
  TrueBoxCase c;
  c.v = box_view(seed);
  c.frame = object_frame(c.v.partial);
  const auto [box, alpha] = exact_box_field(c.v, c.frame, 0.05f);
  c.box = box;
  c.scale.factors = alpha;
  return c;
}

}  // namespace

TEST_CASE("prism estimators complete a box seen from above") {
  const View v = box_view(3);
  const ObjectFrame frame = object_frame(v.partial);
  const ScaleEstimate scale = PrismScaleEstimator{}.estimate(v.partial, frame, 1);
  const nn::Normalization n = normalize_object(v.partial, frame, {}).normalization;
  const Vec3 truth = true_scale_factors(v.mesh, frame, n);
  for (int k = 0; k < 3; ++k) CHECK(scale.factors[k] == Approx(truth[k]).epsilon(0.1));
  const ShapeEstimate shape = make_prism_shape_estimator().estimate(v.partial, frame, scale, 2);
  REQUIRE(shape.points.cols() > 1000);
  REQUIRE(shape.uncertainty.size() == shape.points.cols());
  CHECK(shape.uncertainty.maxCoeff() < 0.2f);
  CHECK(shape.uncertainty.minCoeff() >= 0.0f);
  const Cloud t = sample_surface(v.mesh, 4096, 5);
  const double cd_shape = chamfer_distance(shape.points, t).mean;
  const double cd_visible = chamfer_distance(v.partial, t).mean;
  INFO("prism " << cd_shape << " visible " << cd_visible);
  CHECK(cd_shape < 0.6 * cd_visible);
  // Deterministic per seed.
  const ShapeEstimate again = make_prism_shape_estimator().estimate(v.partial, frame, scale, 2);
  CHECK(again.points == shape.points);
}

TEST_CASE("prism-guided refinement moves prism proposals onto an exact field") {
  const View v = box_view(4);
  const ObjectFrame frame = object_frame(v.partial);
  const auto [box, alpha] = exact_box_field(v, frame, 0.02f);
  PrismGuidedShapeEstimator<FixedSource<BoxImplicit>> est{FixedSource<BoxImplicit>{box, 4}};
  est.refiner.optimizer.settings.lr = 0.005f;
  ScaleEstimate scale;
  scale.factors = alpha;
  const ShapeEstimate shape = est.estimate(v.partial, frame, scale, 7);
  REQUIRE(shape.points.cols() > 1000);
  const MeshDistanceGrid grid(v.mesh, 0.05f);
  double mean = 0.0;
  for (Eigen::Index i = 0; i < shape.points.cols(); ++i) mean += grid.distance(shape.points.col(i));
  mean /= static_cast<double>(shape.points.cols());
  CHECK(mean < 0.0015);
}

TEST_CASE("a field that accepts nothing falls back to the prism, marked uncertain") {
  const View v = box_view(5);
  const ObjectFrame frame = object_frame(v.partial);
  SphereImplicit far;
  far.sdf.center = Vec3(50, 50, 50);
  far.sdf.radius = 0.1f;
  PrismGuidedShapeEstimator<FixedSource<SphereImplicit>> est{FixedSource<SphereImplicit>{far, 4}};
  est.settings.keep_fraction = 0.0f;  // absolute acceptance: 1 - g < 0.2
  est.settings.include_visible = false;
  const ScaleEstimate scale = PrismScaleEstimator{}.estimate(v.partial, frame, 1);
  const ShapeEstimate shape = est.estimate(v.partial, frame, scale, 1);
  REQUIRE(shape.points.cols() > v.partial.cols());
  CHECK(shape.uncertainty.minCoeff() == est.settings.fallback_uncertainty);
}

TEST_CASE("prism-guided estimators reject bad input") {
  const View v = box_view(6);
  const ObjectFrame frame = object_frame(v.partial);
  ScaleEstimate bad;
  bad.factors = Vec3(0, 1, 1);
  CHECK_THROWS_AS(make_prism_shape_estimator().estimate(v.partial, frame, bad, 1), Error);
  CHECK_THROWS_AS(PrismScaleEstimator{}.estimate(Cloud(3, 0), frame, 1), Error);
}

TEST_CASE("the paper's configuration: Gaussian proposals, lr 0.1, kept when 1 - g < 0.2", "[paper]") {
  const View v = box_view(4);
  const ObjectFrame frame = object_frame(v.partial);
  const auto [box, alpha] = exact_box_field(v, frame, 0.05f);
  const auto est = paper_shape_estimator(FixedSource<BoxImplicit>{box, 4});
  CHECK(est.settings.prism_proposals == 0);
  CHECK(est.settings.gaussian_proposals == 16384);
  ScaleEstimate scale;
  scale.factors = alpha;
  const ShapeEstimate shape = est.estimate(v.partial, frame, scale, 7);
  // Accepted proposals only (no observed points added, no fallback): every U below 0.2 ...
  REQUIRE(shape.points.cols() >= est.settings.min_accepted);
  CHECK(shape.uncertainty.maxCoeff() < 0.2f);
  // ... and on the true box.
  const MeshDistanceGrid grid(v.mesh, 0.05f);
  double mean = 0.0;
  for (Eigen::Index i = 0; i < shape.points.cols(); ++i) mean += grid.distance(shape.points.col(i));
  mean /= static_cast<double>(shape.points.cols());
  CHECK(mean < 0.003);
  // The scale estimator's Gaussian start ignores the prism prior: another start, same result type.
  const auto ps = paper_scale_estimator(PrismSource{});
  CHECK(ps.settings.gaussian_start);
  const ScaleEstimate s = ps.estimate(v.partial, frame, 3);
  CHECK(s.factors.allFinite());
  CHECK((s.factors.array() >= 0.05f).all());
  CHECK((s.factors.array() <= 1.6f).all());
}

TEST_CASE(
    "the paper's two readings: every iterate accepts at least what the final one does, "
    "each counted, capped and on the true box",
    "[paper]") {
  const auto [v, frame, box, scale] = true_box_case(4);
  PaperRefinement final_reading;
  final_reading.keep = Keep::final;
  final_reading.max_points = 0;
  PaperRefinement every_reading;
  every_reading.max_points = 0;
  const auto fin = paper_shape_estimator(FixedSource<BoxImplicit>{box, 4}, final_reading);
  const auto every = paper_shape_estimator(FixedSource<BoxImplicit>{box, 4}, every_reading);
  CHECK(every.refiner.settings.keep == Keep::every_iteration);
  const ShapeEstimate a = fin.estimate(v.partial, frame, scale, 7);
  const ShapeEstimate b = every.estimate(v.partial, frame, scale, 7);
  // The final iterates are among every iterate: every accepted final point is also accepted there.
  CHECK(a.accepted == a.points.cols());
  CHECK(b.accepted == b.points.cols());
  CHECK(b.accepted >= a.accepted);
  CHECK(b.accepted <= 16384 * 21);
  CHECK(b.uncertainty.maxCoeff() < 0.2f);
  const MeshDistanceGrid grid(v.mesh, 0.05f);
  double mean = 0.0;
  for (Eigen::Index i = 0; i < b.points.cols(); ++i) mean += grid.distance(b.points.col(i));
  CHECK(mean / static_cast<double>(b.points.cols()) < 0.004);
  // The cap: a seeded subsample of the same accepted points.
  PaperRefinement capped = every_reading;
  capped.max_points = 1000;
  const auto c = paper_shape_estimator(FixedSource<BoxImplicit>{box, 4}, capped);
  const ShapeEstimate e = c.estimate(v.partial, frame, scale, 7);
  REQUIRE(b.accepted > 1000);
  CHECK(e.accepted == b.accepted);
  CHECK(e.points.cols() == 1000);
  CHECK(e.uncertainty.size() == 1000);
  CHECK(c.estimate(v.partial, frame, scale, 7).points == e.points);
  // The cap spread over voxels: as many points, drawn from the same accepted ones, and nearer to
  // every part of the true surface than the uniform draw (the iterates crowd where proposals meet).
  auto spread = c;
  spread.settings.subsample_voxel = 0.04f;
  const ShapeEstimate sp = spread.estimate(v.partial, frame, scale, 7);
  CHECK(sp.accepted == b.accepted);
  CHECK(sp.points.cols() == 1000);
  CHECK(sp.uncertainty.maxCoeff() < 0.2f);
  CHECK(spread.estimate(v.partial, frame, scale, 7).points == sp.points);
  const KdTree truth(sample_surface(v.mesh, 4000, 11));
  const double uniform_cover = chamfer_distance(KdTree(e.points), truth).mean_b_to_a;
  const double spread_cover = chamfer_distance(KdTree(sp.points), truth).mean_b_to_a;
  CHECK(spread_cover < uniform_cover);
  spread.settings.subsample_voxel = -1.0f;
  CHECK_THROWS_WITH(spread.estimate(v.partial, frame, scale, 7), Catch::Contains("subsample_voxel must be >= 0"));
  // Fewer Gaussian proposals: as many refined, each iterate counted, still on the true box.
  PaperRefinement fewer = every_reading;
  fewer.proposals = 2048;
  const auto f = paper_shape_estimator(FixedSource<BoxImplicit>{box, 4}, fewer);
  CHECK(f.settings.gaussian_proposals == 2048);
  const ShapeEstimate g = f.estimate(v.partial, frame, scale, 7);
  CHECK(g.proposal_iterations == 2048 * 20);
  CHECK(g.accepted > 0);
  CHECK(g.accepted <= 2048 * 21);
  double mean_fewer = 0.0;
  for (Eigen::Index i = 0; i < g.points.cols(); ++i) mean_fewer += grid.distance(g.points.col(i));
  CHECK(mean_fewer / static_cast<double>(g.points.cols()) < 0.004);
  fewer.proposals = 0;
  CHECK_THROWS_WITH(paper_shape_estimator(FixedSource<BoxImplicit>{box, 4}, fewer),
                    Catch::Contains("proposals must be positive"));
  // The paper's scale refinement runs at its lr.
  CHECK(learning_rate(paper_scale_estimator(PrismSource{}).refiner.optimizer) == Approx(0.1f));
  CHECK_THROWS_WITH(paper_shape_estimator(FixedSource<BoxImplicit>{box, 4}, PaperRefinement{Keep::final, 0.1f, -1}),
                    Catch::Contains("max_points must be >= 0"));
  // The relative acceptance ranks final proposals only.
  auto bad = paper_shape_estimator(FixedSource<BoxImplicit>{box, 4});
  bad.settings.keep_fraction = 0.9f;
  CHECK_THROWS_WITH(bad.estimate(v.partial, frame, scale, 7), Catch::Contains("Keep::every_iteration"));
}

TEST_CASE(
    "paper-seen: the paper's accepted points followed by every observed point at U 0, and the "
    "prism-guided scale",
    "[paper]") {
  const auto [v, frame, box, scale] = true_box_case(5);
  PaperRefinement seen;
  seen.add_observed = seen.prism_scale = true;
  const auto stated = paper_shape_estimator(FixedSource<BoxImplicit>{box, 4});
  const auto added = paper_shape_estimator(FixedSource<BoxImplicit>{box, 4}, seen);
  const ShapeEstimate a = stated.estimate(v.partial, frame, scale, 7);
  const ShapeEstimate b = added.estimate(v.partial, frame, scale, 7);
  REQUIRE(!a.fallback);
  REQUIRE(b.points.cols() == a.points.cols() + v.partial.cols());
  CHECK(b.accepted == a.accepted);
  CHECK(b.points.leftCols(a.points.cols()) == a.points);
  CHECK(b.points.rightCols(v.partial.cols()) == v.partial);
  CHECK(b.uncertainty.head(a.points.cols()) == a.uncertainty);
  CHECK(b.uncertainty.tail(v.partial.cols()).maxCoeff() == 0.0f);
  // The scale: the prism-guided estimator's (prism start, its lr), not N(0.8, 0.3^2) at 0.1.
  const auto ps = paper_scale_estimator(PrismSource{}, seen);
  const PrismGuidedScaleEstimator<PrismSource> guided{PrismSource{}};
  CHECK(!ps.settings.gaussian_start);
  CHECK(learning_rate(ps.refiner.optimizer) == Approx(learning_rate(guided.refiner.optimizer)));
  CHECK(ps.estimate(v.partial, frame, 3).factors == guided.estimate(v.partial, frame, 3).factors);
  CHECK(paper_scale_estimator(PrismSource{}).estimate(v.partial, frame, 3).factors !=
        guided.estimate(v.partial, frame, 3).factors);
}

TEST_CASE(
    "the shape field's frame: world points map in and back exactly, and the true box "
    "surface is where the exact field is confident",
    "[paper]") {
  const View v = box_view(6);
  const ObjectFrame frame = object_frame(v.partial);
  const auto [box, alpha] = exact_box_field(v, frame, 0.02f);
  PrismGuidedShapeEstimator<FixedSource<BoxImplicit>> est{FixedSource<BoxImplicit>{box, 4}};
  ScaleEstimate scale;
  scale.factors = alpha;
  const auto f = est.field(v.partial, frame, scale, 3);
  const Cloud t = sample_surface(v.mesh, 500, 9);
  const Cloud q = f.to_field(t);
  CHECK((f.field_to_world(q) - t).cwiseAbs().maxCoeff() < 1e-5f);
  Scalars g;
  f.implicit.evaluate(q, g);
  CHECK(g.minCoeff() > 0.9f);  // the analytic field of the true box, on the true surface
  // The field's prism is the estimator's un-scaled prism (the proposals' start).
  CHECK(f.prism.cols() > 0);
  CHECK((f.factors - alpha).norm() == 0.0f);
}
