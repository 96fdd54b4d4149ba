#include "clutterest/explore/world.hpp"

#include <catch2/catch.hpp>

using namespace clutterest;

namespace {
// Counts its calls; observe() says how many pushes it has seen in the first depth pixel.
struct CountingWorld {
  int observed = 0, pushed = 0;
  Observation observe() {
    ++observed;
    Observation o;
    o.depth = Image<float>(1, 1, static_cast<float>(pushed));
    return o;
  }
  PushOutcome execute(const Push& p) {
    ++pushed;
    PushOutcome r;
    r.status = p.object == 3 ? PushStatus::rejected : PushStatus::executed;
    r.message = "push " + std::to_string(pushed);
    return r;
  }
};
}  // namespace

TEST_CASE("AnyWorld forwards every observe and execute to the world it refers to", "[explore][world]") {
  CountingWorld w;
  AnyWorld any(w);
  AnyWorld copy = any;  // a copy refers to the same world
  CHECK(any.observe().depth.data.at(0) == 0.0f);
  Push p;
  p.object = 3;
  const PushOutcome r = copy.execute(p);
  CHECK(r.status == PushStatus::rejected);
  CHECK(r.message == "push 1");
  p.object = 1;
  CHECK(any.execute(p).status == PushStatus::executed);
  CHECK(copy.observe().depth.data.at(0) == 2.0f);
  CHECK(w.observed == 2);
  CHECK(w.pushed == 2);
}
