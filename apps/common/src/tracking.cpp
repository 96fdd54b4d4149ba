#include "clutterest_app/tracking.hpp"

#include <utility>

#include "clutterest/pcl/registration.hpp"

namespace clutterest_app {

struct TrackingRegistration::Impl {
  clutterest::TrackingRegistration chain;
};

TrackingRegistration::TrackingRegistration()
    : impl(std::make_shared<const Impl>(Impl{clutterest::make_tracking_registration()})) {}

TrackingRegistration::TrackingRegistration(std::shared_ptr<const Impl> chain) : impl(std::move(chain)) {}

TrackingRegistration TrackingRegistration::screening() {
  return TrackingRegistration(std::make_shared<const Impl>(Impl{clutterest::make_screening_registration()}));
}

clutterest::RegistrationResult TrackingRegistration::align(const clutterest::Cloud& source,
                                                           const clutterest::Cloud& target,
                                                           const clutterest::Pose& guess) const {
  CLUTTEREST_CHECK(impl != nullptr, "TrackingRegistration: no registration (moved from?)");
  return impl->chain.align(source, target, guess);
}

}  // namespace clutterest_app
