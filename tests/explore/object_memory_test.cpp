// GCC 12 reports false -Wmaybe-uninitialized / -Warray-bounds inside Eigen's AVX-512 code paths
// instantiated by Eigen::umeyama (the test double in memory_fixtures.hpp); the pragma must come
// before the first Eigen include.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
#include "clutterest/explore/object_memory.hpp"

#include <catch2/catch.hpp>

#include "memory_scenarios.hpp"

using namespace clutterest;
using namespace memory_test;

TEST_CASE("object memory keeps identities through scripted rigid motions and recovers them",
          "[memory]") {
  ObjectMemory<ReferenceRegistration> memory;
  check_tracking_sequence(memory, 0.002f, 4.0f * kDeg);
}

TEST_CASE("object memory: a wrong association is rejected by the fitness check", "[memory]") {
  ObjectMemory<ReferenceRegistration> memory;
  check_wrong_association_rejected(memory);
}

TEST_CASE("object memory: two complementary views cover more of the true surface", "[memory]") {
  ObjectMemory<ReferenceRegistration> memory;
  check_two_views_cover_more(memory);
}
