#pragma once
// The object memory's registration in the programs: clutterest::TrackingRegistration (PCL's GICP
// then ICP, pcl/registration.hpp) compiled once, in src/tracking.cpp, so that PCL's registration
// headers and their instances (about 10 s of compiling) stay out of every unit that builds a
// memory explorer. Same chain, same settings, same answers.

#include <memory>

#include "clutterest/geometry/registration.hpp"

namespace clutterest_app {

/// A shared handle: copies share the chain (and GICP's covariance cache, as copies of the
/// chain do).
struct TrackingRegistration {
  struct Impl;
  std::shared_ptr<const Impl> impl;

  /// clutterest::make_tracking_registration(): the alignment the memory accepts.
  TrackingRegistration();
  /// clutterest::make_screening_registration(): pass 2's coarse screening of yaw guesses.
  static TrackingRegistration screening();

  clutterest::RegistrationResult align(const clutterest::Cloud& source, const clutterest::Cloud& target,
                                       const clutterest::Pose& guess) const;

 private:
  explicit TrackingRegistration(std::shared_ptr<const Impl> chain);
};
static_assert(clutterest::Registration<TrackingRegistration>);

}  // namespace clutterest_app
