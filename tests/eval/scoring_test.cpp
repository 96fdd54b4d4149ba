#include "clutterest/eval/scoring.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <vector>

#include "clutterest/objects/primitives.hpp"

using namespace clutterest;

namespace {

Cloud points(std::initializer_list<Vec3> ps) {
  Cloud c(3, static_cast<Eigen::Index>(ps.size()));
  Eigen::Index i = 0;
  for (const Vec3& p : ps) c.col(i++) = p;
  return c;
}

std::set<std::tuple<float, float, float>> columns(const Cloud& c) {
  std::set<std::tuple<float, float, float>> s;
  for (Eigen::Index i = 0; i < c.cols(); ++i) s.emplace(c(0, i), c(1, i), c(2, i));
  return s;
}

}  // namespace

TEST_CASE("resample keeps, subsets or repeats the columns", "[scoring]") {
  Cloud c(3, 10);
  for (int i = 0; i < 10; ++i) c.col(i) = Vec3(static_cast<float>(i), 0.0f, 0.0f);
  CHECK(resample(c, 10, 1) == c);
  const Cloud fewer = resample(c, 4, 7);
  REQUIRE(fewer.cols() == 4);
  const auto f = columns(fewer);
  CHECK(f.size() == 4);  // distinct columns of c
  for (const auto& p : f) CHECK(columns(c).count(p) == 1);
  const Cloud more = resample(c, 25, 7);
  REQUIRE(more.cols() == 25);
  CHECK(columns(more) == columns(c));  // every column at least once, nothing new
  CHECK(resample(c, 4, 7) == fewer);   // seeded
  CHECK_THROWS_AS(resample(Cloud(3, 0), 4, 1), Error);
}

TEST_CASE("missing penalty: capped distance to the nearest estimated point", "[scoring]") {
  const Cloud truth = points({Vec3(0, 0, 0), Vec3(1, 0, 0)});
  const KdTree scene(points({Vec3(0, 0, 0.01f)}));
  const ObjectScore s = missing_penalty(truth, &scene, 0.1);
  CHECK(s.state == ScoreState::missing);
  CHECK(s.cd == Approx((0.01 + 0.1) / 2).epsilon(1e-6));
  CHECK(s.cd_sq == Approx((0.0001 + 0.01) / 2).epsilon(1e-5));
  const ObjectScore none = missing_penalty(truth, nullptr, 0.1);
  CHECK(none.cd == 0.1);
  CHECK(none.cd_sq == Approx(0.01));
}

namespace {
// Two boxes 0.2 m apart, scored with 512 samples each.
struct TwoBoxes {
  ScoringSettings st = [] {
    ScoringSettings s;
    s.points = 512;
    return s;
  }();
  SceneScorer scorer{{make_box(Vec3(0.05f, 0.05f, 0.05f)), make_box(Vec3(0.04f, 0.06f, 0.03f))}, st};
  static Pose at(float x, float y, float z) {
    Pose p = Pose::Identity();
    p.translation() = Vec3(x, y, z);
    return p;
  }
  Pose p0 = at(0.1f, 0.0f, 0.025f);
  Pose p1 = at(-0.1f, 0.05f, 0.015f);
};
}  // namespace

TEST_CASE("SceneScorer: exact estimate, missing object, off the table", "[scoring]") {
  const TwoBoxes b;
  const ScoringSettings& st = b.st;
  const SceneScorer& scorer = b.scorer;
  const Pose &p0 = b.p0, &p1 = b.p1;
  const Cloud exact0 = transform(p0, scorer.truth_local(0));

  // Object 0 estimated exactly (its own truth samples), object 1 hidden.
  const StepScore s0 = scorer.score({&exact0, nullptr}, {p0, p1}, {0, 0});
  CHECK(s0.objects[0].state == ScoreState::estimated);
  CHECK(s0.objects[0].cd == 0.0);
  CHECK(s0.objects[1].state == ScoreState::missing);
  const KdTree tree(exact0);
  const ObjectScore penalty = missing_penalty(transform(p1, scorer.truth_local(1)), &tree, st.missing_cap);
  CHECK(s0.objects[1].cd == penalty.cd);
  CHECK(s0.objects[1].cd > 0.05);  // it lies about 0.2 m away, capped at 0.1
  // The scene CD: every estimated point is on a true surface; object 1's surface is unexplained.
  CHECK(s0.scene_cd > 0.0);

  // Next step: object 1 revealed and estimated exactly, object 0 pushed off the table.
  const Cloud exact1 = transform(p1, scorer.truth_local(1));
  const StepScore s1 = scorer.score({nullptr, &exact1}, {p0, p1}, {1, 0}, &s0);
  CHECK(s1.objects[0].state == ScoreState::off_table);
  CHECK(s1.objects[0].cd == s0.objects[0].cd);  // keeps its step-0 value
  CHECK(s1.objects[1].cd == 0.0);
  CHECK(s1.scene_cd == 0.0);

  CHECK_THROWS_AS(scorer.score({&exact0}, {p0, p1}, {0, 0}), Error);
}

TEST_CASE("SceneScorer: an estimate that matches no object is part of the scene", "[scoring]") {
  const TwoBoxes b;
  const SceneScorer& scorer = b.scorer;
  const Pose &p0 = b.p0, &p1 = b.p1;
  const Cloud exact0 = transform(p0, scorer.truth_local(0));
  const Cloud exact1 = transform(p1, scorer.truth_local(1));
  // Object 1's surface estimated by a segment that no object's mask matched (say, merged with a
  // neighbour): object 1 stays missing, but its penalty and the scene CD see those points.
  const StepScore without = scorer.score({&exact0, nullptr}, {p0, p1}, {0, 0});
  const StepScore with = scorer.score({&exact0, nullptr}, {p0, p1}, {0, 0}, nullptr, {&exact1});
  CHECK(with.objects[1].state == ScoreState::missing);
  CHECK(with.objects[1].cd == 0.0);  // every true point has an estimated point on it
  CHECK(without.objects[1].cd > 0.05);
  CHECK(with.objects[0].cd == without.objects[0].cd);
  CHECK(with.scene_cd == 0.0);
  CHECK(without.scene_cd > 0.0);
  // Empty or null unmatched estimates change nothing.
  const Cloud none(3, 0);
  const StepScore same = scorer.score({&exact0, nullptr}, {p0, p1}, {0, 0}, nullptr, {nullptr, &none});
  CHECK(same.objects[1].cd == without.objects[1].cd);
  CHECK(same.scene_cd == without.scene_cd);
}

TEST_CASE("better rate counts drops beyond the tolerance over every object", "[scoring]") {
  const std::vector<double> before = {0.004, 0.004, 0.004, 0.004};
  const std::vector<double> after = {0.004, 0.00395, 0.0038, std::nan("")};
  CHECK(better_rate(before, after, 0.0) == 0.5);    // 0.00395 and 0.0038
  CHECK(better_rate(before, after, 1e-4) == 0.25);  // only 0.0038
  CHECK(better_rate(before, before, 0.0) == 0.0);
  CHECK_THROWS_AS(better_rate(before, {0.1}, 0.0), Error);
}

TEST_CASE("oracle floor shrinks with the sample count as 1 / sqrt(N)", "[scoring]") {
  const TriangleMesh box = make_box(Vec3(0.1f, 0.1f, 0.1f));
  const double f2k = oracle_floor(box, 2048, 3).mean;
  const double f16k = oracle_floor(box, 16384, 3).mean;
  CHECK(f2k > 0.0);
  CHECK(f16k < f2k);
  CHECK(f2k / f16k == Approx(std::sqrt(8.0)).epsilon(0.15));
}
