#include "clutterest/refine/proposal_refiner.hpp"

#include <catch2/catch.hpp>

#include "clutterest/implicit/analytic.hpp"
#include "clutterest/implicit/hyper_implicit.hpp"

using namespace clutterest;

static_assert(ProposalOptimizer<AdamOptimizer>);
static_assert(ProposalOptimizer<GradientDescent>);
static_assert(ProposalOptimizer<MomentumDescent>);
static_assert(ProposalSampler<GaussianSampler>);
static_assert(CompactableOptimizer<AdamOptimizer> && CompactableOptimizer<GradientDescent> &&
              CompactableOptimizer<MomentumDescent>);

TEST_CASE("refined proposals on an analytic sphere lie on the sphere", "[refine]") {
  const SphereImplicit sphere{{Vec3(0.05f, -0.02f, 0.0f), 0.3f}, 0.01f};
  ProposalRefiner<SphereImplicit> refiner;
  refiner.settings.proposals = 2000;
  refiner.settings.iterations = 60;
  refiner.settings.max_uncertainty = 0.009f;  // |d| < 0.95e-3 accepted
  refiner.optimizer.settings.lr = 0.02f;
  const RefineResult r = refiner.refine(sphere, 7);
  INFO("accepted " << r.points.cols());
  CHECK(r.points.cols() > 1000);  // most proposals reach the surface
  for (Eigen::Index i = 0; i < r.points.cols(); ++i) {
    CHECK(std::abs((r.points.col(i) - sphere.sdf.center).norm() - 0.3f) < 1e-3f);
    CHECK(r.uncertainty[i] < 0.009f);
  }
  // Uncertainties are 1 - g at the returned points.
  Scalars g;
  sphere.evaluate(r.points, g);
  CHECK((Scalars::Ones(g.size()) - g).isApprox(r.uncertainty));
}

TEST_CASE("refined proposals on an analytic box lie on its faces", "[refine]") {
  const Vec3 h(0.3f, 0.2f, 0.15f);
  const BoxImplicit box{{Vec3::Zero(), h}, 0.01f};
  ProposalRefiner<BoxImplicit> refiner;
  refiner.settings.proposals = 2000;
  refiner.settings.iterations = 60;
  refiner.settings.max_uncertainty = 0.009f;
  refiner.optimizer.settings.lr = 0.02f;
  const RefineResult r = refiner.refine(box, 9);
  INFO("accepted " << r.points.cols());
  CHECK(r.points.cols() > 500);
  int on_face = 0;
  for (Eigen::Index i = 0; i < r.points.cols(); ++i) {
    const Vec3 a = r.points.col(i).cwiseAbs();
    const bool inside = (a.array() <= h.array() + 1e-3f).all();
    const bool face = ((a - h).cwiseAbs().array() < 1e-3f).any();
    on_face += inside && face;
  }
  CHECK(on_face == r.points.cols());
}

TEST_CASE("keep = every_iteration collects accepted points of every iterate", "[refine]") {
  const SphereImplicit sphere{{Vec3::Zero(), 0.3f}, 0.05f};
  ProposalRefiner<SphereImplicit> refiner;
  refiner.settings.proposals = 500;
  refiner.settings.iterations = 10;
  const RefineResult fin = refiner.refine(sphere, 3);
  refiner.settings.keep = Keep::every_iteration;
  const RefineResult all = refiner.refine(sphere, 3);
  CHECK(all.points.cols() > fin.points.cols());
  CHECK(all.proposals == fin.proposals);  // same trajectory
  CHECK((all.uncertainty.array() < 0.2f).all());
  // The final iterate's accepted points are the last ones collected.
  CHECK(all.points.rightCols(fin.points.cols()) == fin.points);
}

TEST_CASE("proposals stay inside the clamp box", "[refine]") {
  const SphereImplicit far{{Vec3(2.0f, 0, 0), 0.1f}, 0.05f};  // attracts proposals outside
  ProposalRefiner<SphereImplicit> refiner;
  refiner.settings.proposals = 300;
  refiner.sampler.settings.sigma = Vec3::Constant(1.0f);
  const RefineResult r = refiner.refine(far, 4);
  CHECK(r.proposals.maxCoeff() <= 0.6f);
  CHECK(r.proposals.minCoeff() >= -0.6f);
}

TEST_CASE("same seed gives the same refined points, bit for bit", "[refine]") {
  nn::ImplicitArchitecture a;
  const HyperImplicit f(a, nn::random_implicit_parameters(a, 5, 0.5f));
  ProposalRefiner<HyperImplicit> refiner;
  refiner.settings.proposals = 1000;
  refiner.settings.max_uncertainty = 0.5f;
  const RefineResult r1 = refiner.refine(f, 42);
  const RefineResult r2 = refiner.refine(f, 42);
  CHECK(r1.proposals == r2.proposals);
  CHECK(r1.points == r2.points);
  CHECK(r1.uncertainty == r2.uncertainty);
  CHECK(refiner.refine(f, 43).proposals != r1.proposals);
}

TEST_CASE("convergence skipping freezes each proposal where the full run's short steps begin", "[refine]") {
  // Brute force: the full trajectory, iteration by iteration. A frozen proposal must sit at the
  // full run's iterate k after `patience` short steps, and the gradient evaluations must add up
  // to the sum of those k.
  const SphereImplicit sphere{{Vec3(0.05f, -0.02f, 0.0f), 0.3f}, 0.01f};
  ProposalRefiner<SphereImplicit> full;
  full.settings.proposals = 500;
  full.settings.max_uncertainty = 0.009f;
  full.optimizer.settings.lr = 0.02f;
  const int iterations = 40;
  std::vector<Cloud> ref;
  for (int k = 0; k <= iterations; ++k) {
    full.settings.iterations = k;
    ref.push_back(full.refine(sphere, 7).proposals);
  }
  ProposalRefiner<SphereImplicit> skip = full;
  skip.settings.iterations = iterations;
  skip.settings.converged_step = 2e-3f;
  skip.settings.converged_patience = 2;
  const RefineResult r = skip.refine(sphere, 7);
  Eigen::Index sum = 0;
  int frozen = 0;
  for (Eigen::Index i = 0; i < r.proposals.cols(); ++i) {
    int k = -1;
    for (int j = 0; j <= iterations && k < 0; ++j)
      if (ref[static_cast<std::size_t>(j)].col(i) == r.proposals.col(i)) k = j;
    REQUIRE(k >= 0);
    sum += k;
    if (k < iterations) {
      ++frozen;
      REQUIRE(k >= 2);
      for (int j = k - 1; j <= k; ++j) {
        const float step =
            (ref[static_cast<std::size_t>(j)].col(i) - ref[static_cast<std::size_t>(j) - 1].col(i)).norm();
        CHECK(step < 2e-3f);
      }
    }
  }
  CHECK(r.proposal_iterations == sum);
  CHECK(frozen > 100);  // the test exercises freezing
  CHECK(r.proposal_iterations < 500 * iterations);
  // The accepted points are as good as the full run's.
  for (Eigen::Index i = 0; i < r.points.cols(); ++i)
    CHECK(std::abs((r.points.col(i) - sphere.sdf.center).norm() - 0.3f) < 1e-3f);
  Scalars g;
  sphere.evaluate(r.points, g);
  CHECK((Scalars::Ones(g.size()) - g).isApprox(r.uncertainty));
  full.settings.iterations = iterations;
  CHECK(full.refine(sphere, 7).proposal_iterations == 500 * iterations);
}

TEST_CASE("refiner rejects impossible settings", "[refine]") {
  const SphereImplicit s;
  ProposalRefiner<SphereImplicit> refiner;
  refiner.settings.max_uncertainty = 0.0f;
  CHECK_THROWS_AS(refiner.refine(s, 1), Error);
  refiner.settings.max_uncertainty = 0.2f;
  refiner.settings.box_min = Vec3::Constant(1.0f);
  CHECK_THROWS_AS(refiner.refine(s, 1), Error);
  refiner.settings.box_min = Vec3::Constant(-1.0f);
  refiner.settings.proposals = 0;
  CHECK_THROWS_AS(refiner.refine(s, 1), Error);
  refiner.settings.proposals = 10;
  refiner.settings.converged_step = -1.0f;
  CHECK_THROWS_AS(refiner.refine(s, 1), Error);
  refiner.settings.converged_step = 1e-3f;
  refiner.settings.converged_patience = 0;
  CHECK_THROWS_AS(refiner.refine(s, 1), Error);
}
