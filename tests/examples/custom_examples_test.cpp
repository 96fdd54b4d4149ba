// Examples 02-04 (core only): their printed results against what they must be.

#include <cmath>
#include <set>

#include "run_example.hpp"

TEST_CASE("02_custom_strategy pushes every box once and singulates the row", "[examples]") {
  const example_test::Output r = example_test::run("02_custom_strategy", "custom_strategy");
  INFO(r.out);
  REQUIRE(r.code == 0);
  // The choice lists its strategies with the library's, presets included.
  const std::vector<std::string> offer = example_test::lines_starting(r.out, "strategies: ");
  REQUIRE(offer.size() == 1);
  CHECK(offer[0].find("away-from-neighbour (singulate sideways (example 02))") != std::string::npos);
  CHECK(offer[0].find("guided-fig4") != std::string::npos);
  const std::vector<std::string> pushes = example_test::lines_starting(r.out, "push ");
  REQUIRE(pushes.size() == 3);  // one per object (per-object budget 1), then no candidates
  std::set<int> tracks;
  for (const std::string& line : pushes) {
    CHECK(line.find(": executed") != std::string::npos);
    // object, track, mean uncertainty, start x y, direction x y, distance
    const std::vector<double> v = example_test::numbers(line, ": object");
    REQUIRE(v.size() == 8);
    tracks.insert(static_cast<int>(v[1]));
    CHECK(std::hypot(v[5], v[6]) == Approx(1.0).margin(2e-3));
    CHECK(v[7] == Approx(0.1));
    CHECK((std::abs(v[3]) < 0.5 && std::abs(v[4]) < 0.5));
  }
  CHECK(tracks.size() == 3);
  const example_test::Output bad = example_test::run("02_custom_strategy", "custom_strategy", "away");
  CHECK(bad.code == 1);
  CHECK(bad.out.find("unknown policy 'away'") != std::string::npos);
  CHECK(example_test::lines_starting(r.out, "stop: no_candidates after 3 pushes (3 executed)").size() == 1);
  // The boxes started touching in a row (centres 4 cm apart); now every pair is apart by more
  // than the sum of their half-diagonals (2.9 and 3.6 cm): no two touch.
  const std::vector<std::string> boxes = example_test::lines_starting(r.out, "box now at");
  REQUIRE(boxes.size() == 3);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = i + 1; j < 3; ++j) {
      const auto a = example_test::numbers(boxes[i], "at"), b = example_test::numbers(boxes[j], "at");
      CHECK(std::hypot(a[0] - b[0], a[1] - b[1]) > 0.065);
    }
}

TEST_CASE("03_custom_fusion: the hand values and a map per fusion", "[examples]") {
  const example_test::Output r = example_test::run("03_custom_fusion", "custom_fusion");
  INFO(r.out);
  REQUIRE(r.code == 0);
  // U_shape 0.1, U_scale 0.3. Eq. (7): 0.8 * 0.1 + 0.2 * 0.3 * exp(-1) at the centre, + 0.2 * 0.3
  // at the rim; independent: 1 - 0.9 * (1 - 0.3 * d / r), d / r = 0 and 1.
  const std::vector<double> hand = example_test::numbers_of(r.out, "centre and rim:");
  REQUIRE(hand.size() == 4);
  CHECK(hand[0] == Approx(0.08 + 0.06 * std::exp(-1.0)).margin(1e-4));
  CHECK(hand[1] == Approx(0.14).margin(1e-4));
  CHECK(hand[2] == Approx(0.1).margin(1e-4));
  CHECK(hand[3] == Approx(0.37).margin(1e-4));
  const std::vector<std::string> objects = example_test::lines_starting(r.out, "object ");
  REQUIRE(objects.size() == 3);
  for (const std::string& line : objects) {
    const std::vector<double> v = example_test::numbers(line, "object");  // k, pixels, 2 means, 2 maxima
    REQUIRE(v.size() == 6);
    CHECK(v[1] > 100);
    for (int i = 2; i < 6; ++i) CHECK((v[i] >= 0.0 && v[i] <= 1.0));
    // Per point (a = U_shape >= 0.1, t = d / r) independent - Eq. (7) = 0.2 a + 0.3 t (1 - a)
    // - 0.06 exp(t - 1), negative only for t < 0.01 (by 0.0021 at most): its map is higher.
    CHECK(v[3] > v[2]);
    CHECK(v[5] > v[4]);
  }
  const std::vector<double> target = example_test::numbers_of(r.out, "first push target:");
  REQUIRE(target.size() == 2);
  CHECK((target[0] >= 0 && target[0] < 3 && target[1] >= 0 && target[1] < 3));
}

TEST_CASE("04_custom_implicit: refined proposals lie on the torus", "[examples]") {
  const example_test::Output r = example_test::run("04_custom_implicit", "custom_implicit");
  INFO(r.out);
  REQUIRE(r.code == 0);
  // count, median |d|, max |d| (metres)
  const std::vector<double> initial = example_test::numbers_of(r.out, "initial proposals:");
  const std::vector<double> accepted = example_test::numbers_of(r.out, "accepted (1 - g < 0.2):");
  REQUIRE(initial.size() == 3);
  REQUIRE(accepted.size() == 3);
  CHECK(initial[1] > 0.1);
  // Acceptance alone bounds |d| by sigma / 2 = 1 cm; the refinement does much better (measured:
  // median 0.15 mm, max 2.4 mm, every proposal accepted).
  CHECK(accepted[0] >= 0.95 * initial[0]);
  CHECK(accepted[1] < 0.0005);
  CHECK(accepted[2] < 0.005);
}
