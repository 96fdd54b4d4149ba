#include <catch2/catch.hpp>

#include "clutterest/core/random.hpp"
#include "clutterest/implicit/prism_implicit.hpp"

using namespace clutterest;

namespace {

// A box [-0.05, 0.05]^2 x [0, 0.1] seen exactly from above: top grid, prism from the cloud.
Cloud box_top(float h = 0.1f) {
  std::vector<Vec3> pts;
  for (float x = -0.049f; x < 0.05f; x += 0.002f)
    for (float y = -0.049f; y < 0.05f; y += 0.002f) pts.emplace_back(x, y, h);
  Cloud c(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) c.col(static_cast<Eigen::Index>(i)) = pts[i];
  return c;
}

}  // namespace

TEST_CASE("prism implicit peaks on the prism: 1 on the top, lower on walls and bottom") {
  const PrismSurface prism = extruded_prism(box_top());
  const PrismImplicitSettings s;
  const PrismImplicit f(prism, s);
  const Scalars g = evaluate(f, prism.points);
  for (Eigen::Index i = 0; i < prism.size(); ++i) {
    const PrismPart part = prism.parts[static_cast<std::size_t>(i)];
    if (part == PrismPart::top) REQUIRE(g[i] == Approx(s.top_confidence));
    if (part == PrismPart::bottom) REQUIRE(g[i] >= s.bottom_confidence - 1e-6f);
    if (part != PrismPart::top) REQUIRE(g[i] < s.top_confidence);
  }
  // Walls: highest at the rim, lowest at the table.
  const Scalars w =
      evaluate(f, Cloud(Eigen::Matrix<float, 3, 2>(
                      (Eigen::Matrix<float, 3, 2>() << 0.05f, 0.05f, 0.0f, 0.0f, 0.095f, 0.005f).finished())));
  CHECK(w[0] > w[1]);
  CHECK(w[0] < s.top_confidence);
  // Far from the prism the confidence vanishes; it falls with distance.
  Cloud q(3, 3);
  q << 0.001f, 0.001f, 0.001f, 0.001f, 0.001f, 0.001f, 0.11f, 0.13f, 0.5f;
  const Scalars gq = evaluate(f, q);
  CHECK(gq[0] > gq[1]);
  CHECK(gq[1] > gq[2]);
  CHECK(gq[2] < 1e-6f);
  CHECK(gq[0] == Approx(std::exp(-0.01f * 0.01f / (2 * s.sigma * s.sigma))).epsilon(1e-3));
}

TEST_CASE("prism implicit gradient matches finite differences") {
  const PrismSurface prism = extruded_prism(box_top());
  PrismImplicitSettings s;
  s.neighbors = 1;  // piecewise smooth: check away from Voronoi boundaries
  const PrismImplicit f(prism, s);
  Rng rng(5);
  int checked = 0;
  for (int t = 0; t < 200 && checked < 60; ++t) {
    const Vec3 p(float(rng.uniform(-0.06, 0.06)), float(rng.uniform(-0.06, 0.06)), float(rng.uniform(0.0, 0.13)));
    Cloud P = p;
    Scalars g;
    Cloud dg;
    f.gradient(P, g, dg);
    if (g[0] < 1e-3f) continue;
    const float h = 1e-4f;
    const KdTree tree(prism.points);
    bool same_cell = true;
    Vec3 fd;
    for (int k = 0; k < 3; ++k) {
      Cloud a = P, b = P;
      a(k, 0) += h;
      b(k, 0) -= h;
      const float ga = evaluate(f, a)[0], gb = evaluate(f, b)[0];
      fd[k] = (ga - gb) / (2 * h);
      // Skip points where the nearest prism point changes within the stencil (a kink).
      if (tree.nearest(a.col(0)).index != tree.nearest(p).index ||
          tree.nearest(b.col(0)).index != tree.nearest(p).index)
        same_cell = false;
    }
    if (!same_cell) continue;
    ++checked;
    REQUIRE((fd - dg.col(0)).norm() <= 2e-2f * std::max(1.0f, dg.col(0).norm()));
    (void)g;
  }
  CHECK(checked >= 20);
}

TEST_CASE("gradient ascent on the prism implicit reaches the prism surface") {
  const PrismSurface prism = extruded_prism(box_top());
  const PrismImplicit f(prism);
  Cloud p(3, 2);
  p << 0.0f, 0.07f, 0.0f, 0.0f, 0.115f, 0.05f;  // above the top; beside a wall
  for (int it = 0; it < 200; ++it) {
    Scalars g;
    Cloud dg;
    f.gradient(p, g, dg);
    p += 2e-4f * dg;  // step ~ sigma^2 / g keeps it stable
  }
  CHECK(p(2, 0) == Approx(0.1f).margin(1.5e-3));
  CHECK(p(0, 1) == Approx(0.05f).margin(2.5e-3));
}

TEST_CASE("prism implicit rejects bad input") {
  CHECK_THROWS_AS(PrismImplicit(Cloud(3, 0), Scalars()), Error);
  Cloud c = Cloud::Zero(3, 2);
  CHECK_THROWS_AS(PrismImplicit(c, Scalars::Ones(3)), Error);
  CHECK_THROWS_AS(PrismImplicit(c, Scalars::Constant(2, 1.5f)), Error);
  PrismImplicitSettings s;
  s.sigma = 0;
  CHECK_THROWS_AS(PrismImplicit(c, Scalars::Ones(2), s), Error);
  Scalars g;
  CHECK_THROWS_AS(PrismImplicit().evaluate(c, g), Error);
}
