// Example 04: your own implicit surface, refined by the library's ProposalRefiner.
//
//   custom_implicit
//
// An implicit here is a confidence field g: R^3 -> [0, 1] that is 1 on the surface (the learned
// shape networks are such fields). This one is analytic: a torus (major radius R, tube radius r)
// with g = 1 / (1 + (d / sigma)^2), d the signed distance to the torus. ProposalRefiner draws
// Gaussian proposals and moves them by gradient steps on |1 - g| (the paper's Eq. (3)-(5)), then
// keeps those with 1 - g < 0.2. Prints how far the kept proposals are from the true surface.

#include <clutterest/implicit/implicit.hpp>
#include <clutterest/refine/proposal_refiner.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace clutterest;

namespace {
struct TorusImplicit {
  float major = 0.3f, minor = 0.1f, sigma = 0.02f;  // metres

  // Signed distance to the torus about the z axis, and its gradient.
  float distance(const Vec3& p, Vec3& grad) const {
    const float rho = std::max(std::hypot(p.x(), p.y()), 1e-9f);
    const float a = rho - major, q = std::max(std::hypot(a, p.z()), 1e-9f);
    grad = Vec3(a / q * p.x() / rho, a / q * p.y() / rho, p.z() / q);
    return q - minor;
  }
  // The ImplicitFunction concept: confidences of a 3 x N batch, and their gradients.
  void evaluate(const Cloud& points, Scalars& g) const {
    Cloud unused;
    gradient(points, g, unused);
  }
  void gradient(const Cloud& points, Scalars& g, Cloud& dg) const {
    g.resize(points.cols());
    dg.resize(3, points.cols());
    Vec3 grad;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const float t = distance(points.col(i), grad) / sigma;
      g[i] = 1.0f / (1.0f + t * t);
      dg.col(i) = (-2.0f * t / sigma * g[i] * g[i]) * grad;  // chain rule through d
    }
  }
};
static_assert(ImplicitFunction<TorusImplicit>);

// Median and maximum of |d| over the columns of `points`.
void print_distances(const char* what, const TorusImplicit& torus, const Cloud& points) {
  std::vector<float> d(static_cast<std::size_t>(points.cols()));
  Vec3 grad;
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    d[static_cast<std::size_t>(i)] = std::abs(torus.distance(points.col(i), grad));
  std::sort(d.begin(), d.end());
  std::printf("%s: %ld points, |d| median %.6f m, max %.6f m\n", what, static_cast<long>(points.cols()),
              d.empty() ? 0.0f : d[d.size() / 2], d.empty() ? 0.0f : d.back());
}
}  // namespace

int main() {
  const TorusImplicit torus;
  ProposalRefiner<TorusImplicit> refiner;  // Adam, Gaussian proposals N(0, 0.3^2) per axis
  refiner.settings.proposals = 4096;
  refiner.settings.iterations = 100;
  refiner.optimizer.settings.lr = 0.005f;  // metres per step at the start (Adam)
  const RefineResult r = refiner.refine(torus, /*seed=*/1);
  Cloud initial;
  refiner.sampler.sample(refiner.settings.proposals, 1, initial);  // the same draw, unrefined
  print_distances("initial proposals", torus, initial);
  print_distances("refined proposals", torus, r.proposals);
  print_distances("accepted (1 - g < 0.2)", torus, r.points);
  return r.points.cols() > 0 ? 0 : 1;
}
