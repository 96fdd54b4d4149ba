#include "clutterest/train/dataset.hpp"

#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include <cstdio>

#include "clutterest/geometry/mesh_distance.hpp"
#include "clutterest/objects/catalogue.hpp"

using namespace clutterest;

namespace {
int index_of(const std::vector<ObjectModel>& objects, const char* name) {
  return static_cast<int>(&find_object(objects, name) - objects.data());
}
}  // namespace

TEST_CASE("prepared views hold the true scale factors and the prism input") {
  const auto objects = ycb_catalogue();
  DatasetSettings ds;
  ds.view.max_neighbors = 0;
  ds.view.depth_noise = 0.0f;
  const View v = sample_view(objects, ds.view, 5, index_of(objects, "cracker_box"));
  const PreparedView p = prepare_view(v.partial, v.mesh, v.object, v.category, v.deformation, v.pose, ds.examples, 9);
  REQUIRE(p.prism.cols() == ds.examples.stored_top + ds.examples.stored_inferred);
  // A lone box seen from above: the prism's extents are its extents (to a few grid cells).
  const Vec3 prism_extent = p.prism.rowwise().maxCoeff() - p.prism.rowwise().minCoeff();
  const float cell = ds.examples.input.prism.cell / p.normalization.scale;
  for (int k = 0; k < 3; ++k) CHECK(std::abs(prism_extent[k] - p.factors[k]) < 3.0f * cell + 0.02f * p.factors[k]);
  // The longest side spans the unit (normalisation fill = 1).
  CHECK(p.factors.maxCoeff() == Approx(1.0f).epsilon(0.05));
  // The true mesh in the normalised frame has the true factors as its extents.
  const TriangleMesh m = p.normalized_mesh(objects);
  const Vec3 ext = m.vertices.rowwise().maxCoeff() - m.vertices.rowwise().minCoeff();
  for (int k = 0; k < 3; ++k) CHECK(ext[k] == Approx(p.factors[k]).epsilon(1e-4));
}

TEST_CASE("shape and scale examples: 4-channel prism input, exact labels, deterministic") {
  const auto objects = ycb_catalogue();
  DatasetSettings ds;
  ds.examples.factor_noise = 0.0f;  // un-scale by the true factors, so labels can be re-checked
  const PreparedView p = dataset_view(objects, ds, 3);
  const TrainingExample a = shape_example(p, objects, ds.examples, 11);
  const TrainingExample b = shape_example(p, objects, ds.examples, 11);
  CHECK(a.input == b.input);
  CHECK(a.queries == b.queries);
  const int n = ds.examples.input.top_points + ds.examples.input.inferred_points;
  REQUIRE(a.input.rows() == 4);
  REQUIRE(a.input.cols() == n);
  int flagged = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    REQUIRE((a.input(3, i) == 0.0f || a.input(3, i) == 1.0f));
    flagged += a.input(3, i) == 1.0f;
  }
  CHECK(flagged == ds.examples.input.top_points);
  TriangleMesh m = p.normalized_mesh(objects);
  m.vertices = p.factors.cwiseInverse().asDiagonal() * m.vertices;
  const float t = ds.examples.shape_queries.surface_threshold;
  for (Eigen::Index i = 0; i < a.queries.cols(); i += 7) {
    const float d = point_mesh_distance_brute_force(m, a.queries.col(i));
    if (std::abs(d - t) < 1e-5f) continue;
    REQUIRE(a.labels[i] == (d <= t ? 1.0f : 0.0f));
  }
  const TrainingExample s = scale_example(p, ds.examples, 4);
  REQUIRE(s.input.rows() == 4);
  for (Eigen::Index i = 0; i < s.queries.cols(); ++i)
    REQUIRE(s.labels[i] == (scaled_iou(s.queries.col(i), p.factors) >= 0.75f ? 1.0f : 0.0f));
}

TEST_CASE("view generation is deterministic and the cache round-trips") {
  const auto objects = ycb_catalogue();
  DatasetSettings ds;
  ds.threads = 2;
  const auto a = generate_views(objects, ds, 0, 6, [](std::size_t) {});
  ds.threads = 1;
  const auto b = generate_views(objects, ds, 0, 6, [](std::size_t) {});
  const std::string path = std::string(CLUTTEREST_BINARY_DIR) + "/dataset_test_views.bin";
  save_views(path, a, 42);
  const auto c = load_views(path, 42);
  CHECK_THROWS_AS(load_views(path, 43), Error);
  std::remove(path.c_str());
  REQUIRE(c.size() == a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].prism == b[i].prism);
    CHECK(a[i].prism == c[i].prism);
    CHECK(a[i].visible == c[i].visible);
    CHECK(a[i].factors == c[i].factors);
    CHECK(a[i].category == c[i].category);
    CHECK(a[i].pose.matrix() == c[i].pose.matrix());
  }
}
