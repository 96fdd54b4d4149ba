// A user's program: the installed headers and the PCL adapter.
#include <clutterest/core/random.hpp>
#include <clutterest/core/types.hpp>
#include <clutterest/geometry/object_frame.hpp>

#include <cstdio>

int main() {
  clutterest::Rng rng(7);
  clutterest::Cloud c(3, 100);
  for (int i = 0; i < 100; ++i) {
    c.col(i) = clutterest::Vec3(float(rng.uniform()), float(rng.uniform()), 0.f);
  }
  const auto frame = clutterest::object_frame(c);
  std::printf("centroid %.3f %.3f\n", frame.centroid.x(), frame.centroid.y());
  return frame.centroid.allFinite() ? 0 : 1;
}
