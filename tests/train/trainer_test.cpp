#include <catch2/catch.hpp>

#include "clutterest_test/paths.hpp"

#include "clutterest/train/trainer.hpp"  // first: see the note in the header

#include <cstdio>

#include "../geometry/test_meshes.hpp"
#include "clutterest/train/labels.hpp"

using namespace clutterest;

namespace {

nn::HyperNetworkArchitecture tiny_architecture() {
  nn::HyperNetworkArchitecture a;
  a.encoder.in_channels = 3;
  a.encoder.widths = {16, 32};
  a.trunk = {32};
  a.implicit.widths = {3, 8, 8, 1};
  return a;
}

// Boxes of different sizes: input = surface samples, queries labelled on the true box.
std::vector<TrainingExample> box_examples(int n) {
  std::vector<TrainingExample> out;
  ShapeQuerySettings qs;
  qs.uniform = 64;
  qs.near_surface = 64;
  qs.on_surface = 64;
  qs.surface_threshold = 0.05f;  // a thick shell keeps the tiny problem learnable
  qs.volume_min = Vec3::Constant(-0.6f);
  qs.volume_max = Vec3::Constant(0.6f);
  for (int i = 0; i < n; ++i) {
    const Vec3 h(0.2f + 0.05f * float(i % 3), 0.3f - 0.05f * float(i % 2), 0.25f);
    const TriangleMesh box = test::box_mesh(-h, h);
    TrainingExample e;
    e.input = sample_surface(box, 64, 100 + i);
    const LabeledQueries q = shape_queries(box, Cloud(3, 0), qs, 200 + i);
    e.queries = q.points;
    e.labels = q.labels;
    out.push_back(std::move(e));
  }
  return out;
}

// The same with an implicit the fused training kernel supports (3 -> 32 -> 32 -> 1).
nn::HyperNetworkArchitecture kernel_architecture() {
  nn::HyperNetworkArchitecture a = tiny_architecture();
  a.implicit.widths = {3, 32, 32, 1};
  return a;
}

std::vector<const TrainingExample*> pointers(const std::vector<TrainingExample>& v) {
  std::vector<const TrainingExample*> p;
  for (const auto& e : v) p.push_back(&e);
  return p;
}

}  // namespace

TEST_CASE("a tiny training run on a fixed mini-batch halves the loss") {
  const auto examples = box_examples(8);
  const auto batch = pointers(examples);
  TrainerSettings s;
  s.adam.lr = 3e-3f;
  s.shards = 4;
  HyperTrainer trainer(nn::HyperNetwork(tiny_architecture(), 1), s);
  const double before = trainer.evaluate(batch).loss;
  for (int it = 0; it < 150; ++it) trainer.step(batch);
  const double after = trainer.evaluate(batch).loss;
  INFO("loss " << before << " -> " << after);
  CHECK(after < 0.5 * before);
  CHECK(trainer.steps() == 150);
}

TEST_CASE("training steps are identical for any thread count") {
  const auto examples = box_examples(6);
  const auto batch = pointers(examples);
  TrainerSettings s;
  s.adam.lr = 1e-3f;
  s.shards = 3;
  s.threads = 1;
  HyperTrainer a(nn::HyperNetwork(tiny_architecture(), 2), s);
  s.threads = 2;
  HyperTrainer b(nn::HyperNetwork(tiny_architecture(), 2), s);
  for (int it = 0; it < 5; ++it) {
    const BatchLoss la = a.step(batch), lb = b.step(batch);
    REQUIRE(la.loss == lb.loss);
  }
  const auto pa = a.net.parameters(), pb = b.net.parameters();
  for (std::size_t k = 0; k < pa.size(); ++k) REQUIRE(pa[k].tensor->value == pb[k].tensor->value);
}

TEST_CASE("training steps through the implicit kernel are identical for any thread count") {
  const auto examples = box_examples(6);
  const auto batch = pointers(examples);
  REQUIRE(nn::kernel::supports(kernel_architecture().implicit));
  TrainerSettings s;
  s.adam.lr = 1e-3f;
  s.shards = 3;
  s.threads = 1;
  HyperTrainer a(nn::HyperNetwork(kernel_architecture(), 2), s);
  s.threads = 2;
  HyperTrainer b(nn::HyperNetwork(kernel_architecture(), 2), s);
  for (int it = 0; it < 5; ++it) {
    const BatchLoss la = a.step(batch), lb = b.step(batch);
    REQUIRE(la.loss == lb.loss);
    REQUIRE(la.accuracy == lb.accuracy);
  }
  const auto pa = a.net.parameters(), pb = b.net.parameters();
  for (std::size_t k = 0; k < pa.size(); ++k) REQUIRE(pa[k].tensor->value == pb[k].tensor->value);
}

TEST_CASE("the implicit kernel's training step has the Eigen path's loss and gradient") {
  const auto examples = box_examples(6);
  const auto batch = pointers(examples);
  TrainerSettings s;
  s.shards = 4;
  s.positive_weight = 2.0f;
  HyperTrainer fused(nn::HyperNetwork(kernel_architecture(), 4), s);
  s.implicit_kernel = false;
  HyperTrainer eigen(nn::HyperNetwork(kernel_architecture(), 4), s);
  const BatchLoss ef = fused.evaluate(batch), ee = eigen.evaluate(batch);  // forward only
  CHECK(ef.loss == Approx(ee.loss).epsilon(1e-5));
  CHECK(ef.accuracy == Approx(ee.accuracy).epsilon(1e-2));
  for (int it = 0; it < 2; ++it) {  // the second step reuses every buffer
    if (it > 0) {                   // at the same parameters (Adam's first steps are +-lr wherever g is tiny)
      const auto pf = fused.net.parameters(), pe = eigen.net.parameters();
      for (std::size_t k = 0; k < pf.size(); ++k) pe[k].tensor->value = pf[k].tensor->value;
    }
    const BatchLoss lf = fused.step(batch), le = eigen.step(batch);
    CHECK(lf.loss == Approx(le.loss).epsilon(1e-5));
    CHECK(lf.accuracy == Approx(le.accuracy).epsilon(1e-2));
    CHECK(lf.grad_norm == Approx(le.grad_norm).epsilon(1e-4));
    const auto pf = fused.net.parameters(), pe = eigen.net.parameters();
    bool differs = false;  // the kernel ran: its float sums differ from Eigen's in the last bits
    for (std::size_t k = 0; k < pf.size(); ++k) {
      INFO("step " << it << ", " << pf[k].name);
      const nn::Matrix& g = pe[k].tensor->grad;
      CHECK(g.norm() > 0.0f);
      CHECK((pf[k].tensor->grad - g).norm() <= 1e-4f * g.norm());
      differs = differs || pf[k].tensor->grad != g;
    }
    CHECK(differs);
  }
}

TEST_CASE("the encoder kernel's training step has the Eigen path's loss and gradient") {
  const auto examples = box_examples(6);
  const auto batch = pointers(examples);
  TrainerSettings s;
  s.shards = 3;
  REQUIRE(s.encoder_kernel);  // the default
  HyperTrainer fused(nn::HyperNetwork(tiny_architecture(), 6), s);
  s.encoder_kernel = false;
  HyperTrainer eigen(nn::HyperNetwork(tiny_architecture(), 6), s);
  // Biases off 0 (they start at 0, where the kernel's sum from the bias is Eigen's sum), the same
  // in both.
  for (std::size_t k = 0; k < fused.net.encoder.layers.size(); ++k) {
    Rng rng(derive_seed(7, k));
    nn::Matrix& b = fused.net.encoder.layers[k].b.value;
    for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = static_cast<float>(rng.uniform(-0.2, 0.2));
    eigen.net.encoder.layers[k].b.value = b;
  }
  const BatchLoss lf = fused.step(batch), le = eigen.step(batch);
  CHECK(lf.loss == Approx(le.loss).epsilon(1e-5));
  CHECK(lf.grad_norm == Approx(le.grad_norm).epsilon(1e-4));
  const auto pf = fused.net.parameters(), pe = eigen.net.parameters();
  bool differs = false;
  for (std::size_t k = 0; k < pf.size(); ++k) {
    INFO(pf[k].name);
    const nn::Matrix& g = pe[k].tensor->grad;
    CHECK((pf[k].tensor->grad - g).norm() <= 1e-4f * g.norm() + 1e-12f);
    differs = differs || pf[k].tensor->grad != g;
  }
  CHECK(differs);
}

TEST_CASE("a training step's gradient equals one backward pass over the whole batch") {
  // The trainer splits the batch into shards, runs the head once over all of them and skips
  // the encoder columns without gradient; the reference does none of that.
  const auto examples = box_examples(6);
  const auto batch = pointers(examples);
  TrainerSettings s;
  s.shards = 4;
  s.positive_weight = 2.0f;
  HyperTrainer trainer(nn::HyperNetwork(tiny_architecture(), 4), s);
  nn::HyperNetwork ref = trainer.net;
  ref.zero_grad();
  nn::Matrix X(3, 6 * 64);
  std::vector<Eigen::Index> offsets{0};
  for (int i = 0; i < 6; ++i) {
    X.middleCols(i * 64, 64) = examples[static_cast<std::size_t>(i)].input;
    offsets.push_back((i + 1) * 64);
  }
  nn::HyperNetworkCache cache;
  const nn::Matrix params = ref.forward(X, offsets, cache);
  nn::Matrix dparams = nn::Matrix::Zero(params.rows(), params.cols());
  nn::ImplicitCache ic;
  Eigen::RowVectorXf dlogit;
  for (int i = 0; i < 6; ++i) {
    const auto& e = examples[static_cast<std::size_t>(i)];
    nn::implicit_forward(ref.architecture.implicit, params.col(i).data(), e.queries, ic);
    detail::bce_on_logits(ic.logit, e.labels, 2.0f, 6.0, &dlogit);
    nn::implicit_backward(ref.architecture.implicit, params.col(i).data(), ic, dlogit, dparams.col(i).data(), nullptr);
  }
  ref.backward(cache, dparams);
  trainer.step(batch);  // the master's grads hold the batch gradient after the step
  const auto pt = trainer.net.parameters(), pr = ref.parameters();
  REQUIRE(pt.size() == pr.size());
  for (std::size_t k = 0; k < pt.size(); ++k) {
    INFO(pt[k].name);
    const nn::Matrix& g = pr[k].tensor->grad;
    CHECK(g.norm() > 0.0f);
    CHECK((pt[k].tensor->grad - g).norm() <= 1e-5f * g.norm());
  }
}

TEST_CASE("the BCE gradient matches finite differences") {
  Eigen::RowVectorXf z(4);
  z << -2.0f, -0.1f, 0.3f, 4.0f;
  Scalars y(4);
  y << 0, 1, 0, 1;
  Eigen::RowVectorXf d;
  detail::bce_on_logits(z, y, 2.0f, 1.0, &d);
  for (int i = 0; i < 4; ++i) {
    Eigen::RowVectorXf a = z, b = z;
    a[i] += 1e-3f;
    b[i] -= 1e-3f;
    const double fd = (detail::bce_on_logits(a, y, 2.0f, 1.0, nullptr).first -
                       detail::bce_on_logits(b, y, 2.0f, 1.0, nullptr).first) /
                      2e-3;
    CHECK(d[i] == Approx(fd).epsilon(1e-2).margin(1e-4));
  }
}

TEST_CASE("checkpoints restore the network and Adam exactly") {
  const auto examples = box_examples(4);
  const auto batch = pointers(examples);
  TrainerSettings s;
  s.adam.lr = 1e-3f;
  HyperTrainer a(nn::HyperNetwork(tiny_architecture(), 3), s);
  for (int it = 0; it < 3; ++it) a.step(batch);
  const std::string path = std::string(CLUTTEREST_BINARY_DIR) + "/trainer_test.ckpt";
  a.save_checkpoint(path);
  HyperTrainer b(nn::HyperNetwork(tiny_architecture(), 99), s);
  b.load_checkpoint(path);
  CHECK(b.steps() == 3);
  a.step(batch);
  b.step(batch);
  const auto pa = a.net.parameters(), pb = b.net.parameters();
  for (std::size_t k = 0; k < pa.size(); ++k) REQUIRE(pa[k].tensor->value == pb[k].tensor->value);
  auto other = tiny_architecture();
  other.trunk = {16};
  HyperTrainer c(nn::HyperNetwork(other, 1), s);
  CHECK_THROWS_AS(c.load_checkpoint(path), Error);
  CHECK_THROWS_AS(c.load_checkpoint(path + ".missing"), Error);
  std::remove(path.c_str());
}

TEST_CASE("gradient clipping scales the batch gradient to clip_norm and keeps its direction") {
  const auto ex = box_examples(4);
  const auto batch = pointers(ex);
  TrainerSettings s;
  s.threads = 1;
  HyperTrainer free(nn::HyperNetwork(tiny_architecture(), 5), s);
  const BatchLoss a = free.step(batch);
  REQUIRE(a.grad_norm > 0.0);
  // The reported norm is the norm of the gradient left in the network.
  double sq = 0.0;
  for (const auto& p : free.net.parameters()) sq += p.tensor->grad.cast<double>().squaredNorm();
  CHECK(std::sqrt(sq) == Approx(a.grad_norm).epsilon(1e-5));
  s.clip_norm = static_cast<float>(0.25 * a.grad_norm);
  HyperTrainer clipped(nn::HyperNetwork(tiny_architecture(), 5), s);
  const BatchLoss b = clipped.step(batch);
  CHECK(b.grad_norm == Approx(a.grad_norm).epsilon(1e-6));  // reported before clipping
  auto pa = free.net.parameters(), pb = clipped.net.parameters();
  double sb = 0.0, dot = 0.0;
  for (std::size_t k = 0; k < pa.size(); ++k) {
    sb += pb[k].tensor->grad.cast<double>().squaredNorm();
    dot += (pa[k].tensor->grad.cast<double>().array() * pb[k].tensor->grad.cast<double>().array()).sum();
  }
  CHECK(std::sqrt(sb) == Approx(s.clip_norm).epsilon(1e-4));
  CHECK(dot / (std::sqrt(sb) * a.grad_norm) == Approx(1.0).epsilon(1e-5));  // same direction
  // A clip above the norm changes nothing: the same values after the step.
  s.clip_norm = static_cast<float>(2.0 * a.grad_norm);
  HyperTrainer loose(nn::HyperNetwork(tiny_architecture(), 5), s);
  loose.step(batch);
  auto pl = loose.net.parameters();
  for (std::size_t k = 0; k < pa.size(); ++k) CHECK(pl[k].tensor->value == pa[k].tensor->value);
  s.clip_norm = -1.0f;
  CHECK_THROWS_AS(HyperTrainer(nn::HyperNetwork(tiny_architecture(), 5), s), Error);
}
