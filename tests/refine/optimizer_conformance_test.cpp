// The ProposalOptimizer / CompactableOptimizer contract, for every optimiser: one step on the
// quadratic L = |x - c|^2 / 2 (gradient x - c) is the policy's analytic first update; a zero
// gradient moves nothing; steps descend the quadratic; compact(state, keep) continues exactly as
// the full batch would on the kept proposals; bad settings throw at init.

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "clutterest/core/random.hpp"
#include "clutterest/refine/optimizers.hpp"

using namespace clutterest;

namespace optimizer_conformance {
// The first update of each policy for gradient g (defaults, lr set by the caller).
Cloud first_step(const AdamOptimizer& o, const Cloud& g) {  // m_hat = g, v_hat = g^2
  return -o.settings.lr * (g.array() / (g.array().abs() + o.settings.eps)).matrix();
}
Cloud first_step(const GradientDescent& o, const Cloud& g) { return -o.settings.lr * g; }
Cloud first_step(const MomentumDescent& o, const Cloud& g) { return -o.settings.lr * g; }  // v = g

template <class O>
O with_lr(float lr) {
  O o;
  o.settings.lr = lr;
  return o;
}
Cloud random_cloud(Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Cloud c(3, n);
  for (Eigen::Index i = 0; i < c.size(); ++i) c.data()[i] = static_cast<float>(rng.uniform(-0.5, 0.5));
  return c;
}
}  // namespace optimizer_conformance

#define CLUTTEREST_OPTIMIZERS AdamOptimizer, GradientDescent, MomentumDescent

TEMPLATE_TEST_CASE("optimizer contract: the first step on a quadratic, a zero gradient stays", "[refine][conformance]",
                   CLUTTEREST_OPTIMIZERS) {
  STATIC_REQUIRE(CompactableOptimizer<TestType>);
  using namespace optimizer_conformance;
  const TestType o = with_lr<TestType>(0.05f);
  const Cloud c = random_cloud(7, 1);
  Cloud x = random_cloud(7, 2);
  const Cloud x0 = x;
  auto s = o.init(x);
  const Cloud g = x - c;
  o.step(s, x, g);
  CHECK((x - (x0 + first_step(o, g))).cwiseAbs().maxCoeff() <= 1e-6f);
  // At the minimum nothing moves, on the first step or any later one.
  Cloud at = c;
  auto s0 = o.init(at);
  for (int k = 0; k < 3; ++k) o.step(s0, at, Cloud(Cloud::Zero(3, 7)));
  CHECK(at == c);
}

TEMPLATE_TEST_CASE("optimizer contract: steps descend the quadratic", "[refine][conformance]", CLUTTEREST_OPTIMIZERS) {
  using namespace optimizer_conformance;
  const TestType o = with_lr<TestType>(0.02f);  // gradient descent: |x - c| * 0.98^200 = 0.018 |x - c|
  const Cloud c = random_cloud(50, 3);
  Cloud x = random_cloud(50, 4);
  const double before = (x - c).norm();
  auto s = o.init(x);
  for (int k = 0; k < 200; ++k) o.step(s, x, Cloud(x - c));
  CHECK((x - c).norm() < 0.1 * before);
}

TEMPLATE_TEST_CASE("optimizer contract: compact() keeps the kept proposals' state", "[refine][conformance]",
                   CLUTTEREST_OPTIMIZERS) {
  using namespace optimizer_conformance;
  const TestType o = with_lr<TestType>(0.02f);
  const Cloud c = random_cloud(9, 5);
  // Full batch: 8 steps. Compacted: 3 steps, keep proposals 7, 2, 4 (in that order), 5 more.
  Cloud full = random_cloud(9, 6);
  Cloud part = full;
  auto sf = o.init(full);
  auto sp = o.init(part);
  for (int k = 0; k < 8; ++k) o.step(sf, full, Cloud(full - c));
  for (int k = 0; k < 3; ++k) o.step(sp, part, Cloud(part - c));
  const std::vector<Eigen::Index> keep = {7, 2, 4};
  o.compact(sp, keep);
  Cloud kept(3, 3), ck(3, 3);
  for (int j = 0; j < 3; ++j) kept.col(j) = part.col(keep[j]), ck.col(j) = c.col(keep[j]);
  for (int k = 0; k < 5; ++k) o.step(sp, kept, Cloud(kept - ck));
  for (int j = 0; j < 3; ++j) CHECK((kept.col(j) - full.col(keep[j])).cwiseAbs().maxCoeff() <= 1e-6f);
  // Compacting before the first step: the next step is the first step of the kept proposals.
  const Cloud early = random_cloud(9, 6);
  auto se = o.init(early);
  o.compact(se, keep);
  Cloud ek(3, 3);
  for (int j = 0; j < 3; ++j) ek.col(j) = early.col(keep[j]);
  const Cloud ek0 = ek, g = ek - ck;
  o.step(se, ek, g);
  CHECK((ek - (ek0 + first_step(o, g))).cwiseAbs().maxCoeff() <= 1e-6f);
}

TEMPLATE_TEST_CASE("optimizer contract: a non-positive learning rate throws at init", "[refine][conformance]",
                   CLUTTEREST_OPTIMIZERS) {
  using namespace optimizer_conformance;
  const Cloud x = random_cloud(2, 7);
  CHECK_THROWS_AS(with_lr<TestType>(0.0f).init(x), Error);
  CHECK_THROWS_AS(with_lr<TestType>(-0.1f).init(x), Error);
  CHECK_THROWS_AS(with_lr<TestType>(std::nanf("")).init(x), Error);
}
