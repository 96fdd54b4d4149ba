#pragma once
// Training of a hyper-network (shape or scale) with binary cross-entropy on labelled queries
// (docs/training.md; the paper: Adam lr 1e-4, batch 32).
//
// One step over a batch: the batch is cut into a fixed number of shards (independent of the
// thread count); each shard runs forward + backward on its own replica of the network, and the
// shard gradients are summed in shard order. The result is bit-identical for any thread count.
// Adam keeps its moments here (nn::adam_update does the arithmetic) so that a checkpoint can
// store and restore them exactly.
//
// The emitted implicit runs, per example, through the fused training kernel
// (nn/implicit_train_kernel.hpp) when its architecture is one the kernel supports, otherwise
// through the Eigen reference (nn/implicit_mlp.hpp); each example is computed by one thread either
// way.

#include "clutterest/nn/layers.hpp"
#include "clutterest/nn/adam.hpp"
#include "clutterest/nn/hyper_network.hpp"
#include "clutterest/nn/implicit_train_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "clutterest/core/error.hpp"
#include "clutterest/core/parallel.hpp"
#include "clutterest/core/types.hpp"

namespace clutterest {

/// One training example: the network input of one object and its labelled queries.
struct TrainingExample {
  nn::Matrix input;  ///< channels x N (normalised frame)
  Cloud queries;     ///< 3 x Q, where the implicit is evaluated
  Scalars labels;    ///< Q values in [0, 1]
};

struct TrainerSettings {
  nn::AdamSettings adam{1e-4f, 0.9f, 0.999f, 1e-8f, 0.0f};  ///< the paper's lr 1e-4
  int shards = 8;                ///< fixed split of a batch (determinism does not depend on threads)
  int threads = 2;               ///< worker threads (0 = all cores)
  float positive_weight = 1.0f;  ///< BCE weight of label-1 queries (class balance)
  /// > 0: the batch gradient is scaled down to this global L2 norm when it is larger (a guard
  /// against the rare spike that sends the multiplicative HyperPCR layers into a dead state).
  float clip_norm = 0.0f;
  /// The emitted implicit through the fused kernel where it supports the architecture
  /// (nn::kernel::supports); false: always the Eigen reference (the kernel's "before").
  bool implicit_kernel = true;
  /// The point encoder's layers through the fused dense + ReLU kernel (nn/dense_kernel.hpp) where
  /// it takes them; false: Eigen's product, then the bias and the ReLU (the estimators' path).
  bool encoder_kernel = true;

  void validate() const {
    nn::check_adam_settings(adam);
    CLUTTEREST_CHECK(shards >= 1, "trainer: shards must be >= 1");
    CLUTTEREST_CHECK(std::isfinite(clip_norm) && clip_norm >= 0.0f, "trainer: clip_norm must be finite and >= 0");
    CLUTTEREST_CHECK(threads >= 0, "trainer: threads must be >= 0");
    CLUTTEREST_CHECK(positive_weight > 0.0f, "trainer: positive_weight must be positive");
  }
};

/// BCE statistics of a batch.
struct BatchLoss {
  double loss = 0.0;       ///< mean over examples of the mean (weighted) BCE over queries
  double accuracy = 0.0;   ///< mean share of queries classified right at g = 0.5
  double grad_norm = 0.0;  ///< step(): global L2 norm of the batch gradient, before clipping
};

namespace detail {

/// Weighted BCE of one example on its q logits; writes dL/dlogit (already divided by q and by
/// the batch size `batch`) into dlogit (q floats) when non-null. Returns {loss, accuracy}.
inline std::pair<double, double> bce_on_logits(const float* logit, Eigen::Index q, const Scalars& y,
                                               float positive_weight, double batch, float* dlogit) {
  CLUTTEREST_CHECK(q > 0 && y.size() == q, "trainer: one label per logit");
  double loss = 0.0, correct = 0.0;
  const double scale = 1.0 / (static_cast<double>(q) * batch);
  for (Eigen::Index i = 0; i < q; ++i) {
    const double z = logit[i], t = y[i];
    const double w = t > 0.5 ? positive_weight : 1.0;
    // log(1 + exp(-|z|)) + max(z, 0) - z t: stable BCE with logits.
    loss += w * (std::max(z, 0.0) - z * t + std::log1p(std::exp(-std::abs(z))));
    correct += ((z > 0.0) == (t > 0.5)) ? 1.0 : 0.0;
    if (dlogit) {
      const double g = 1.0 / (1.0 + std::exp(-z));
      dlogit[i] = static_cast<float>(w * (g - t) * scale);
    }
  }
  return {loss / static_cast<double>(q), correct / static_cast<double>(q)};
}

/// The same on a row of logits; resizes dlogit to it.
inline std::pair<double, double> bce_on_logits(const Eigen::RowVectorXf& logit, const Scalars& y, float positive_weight,
                                               double batch, Eigen::RowVectorXf* dlogit) {
  if (dlogit) dlogit->resize(logit.size());
  return bce_on_logits(logit.data(), logit.size(), y, positive_weight, batch, dlogit ? dlogit->data() : nullptr);
}

}  // namespace detail

/// Per-shard working memory of a training step, kept across steps (no reallocation when the
/// batch shape repeats).
struct TrainerShardBuffers {
  nn::Matrix X;
  nn::HyperNetworkCache cache;
  nn::Matrix params, dparams;
  nn::ImplicitCache implicit;
  Eigen::RowVectorXf dlogit;
  // The fused kernel's path: the example's packed implicit, activations, logits and dL/dlogit.
  std::optional<nn::kernel::PackedImplicit> packed;
  nn::kernel::TrainKernelBuffers kernel;
  std::vector<float> logits, dlogits;
};

class HyperTrainer {
 public:
  TrainerSettings settings;
  nn::HyperNetwork net;

  HyperTrainer() = default;
  HyperTrainer(nn::HyperNetwork network, const TrainerSettings& s) : settings(s), net(std::move(network)) {
    s.validate();
    CLUTTEREST_CHECK(!net.empty(), "trainer: the network is empty");
    for (const auto& p : net.parameters()) {
      m_.push_back(nn::Matrix::Zero(p.tensor->value.rows(), p.tensor->value.cols()));
      v_.push_back(nn::Matrix::Zero(p.tensor->value.rows(), p.tensor->value.cols()));
    }
  }

  long steps() const { return t_; }

  /// One Adam step on the mean loss of `batch`; returns the batch's loss before the step.
  BatchLoss step(const std::vector<const TrainingExample*>& batch) {
    settings.validate();
    CLUTTEREST_CHECK(!batch.empty(), "trainer: empty batch");
    const int shards = std::min<int>(settings.shards, static_cast<int>(batch.size()));
    if (static_cast<int>(replicas_.size()) != shards) {
      replicas_.assign(static_cast<std::size_t>(shards), net);
      buffers_.assign(static_cast<std::size_t>(shards), TrainerShardBuffers{});
    }
    std::vector<BatchLoss> shard_loss(static_cast<std::size_t>(shards));
    ThreadPool& pool = pool_.get(settings.threads);  // four loops a step: no thread start in each
    const Eigen::Index n = static_cast<Eigen::Index>(batch.size());
    head_in_.resize(net.architecture.head_inputs(), n);
    head_grad_.resize(net.head.out(), n);
    pool.run(static_cast<std::size_t>(shards), [&](std::size_t s) {
      nn::HyperNetwork& r = replicas_[s];
      copy_values(net, r);  // the encoder and the trunk: the head is the master's
      r.encoder.zero_grad();
      for (auto& t : r.trunk) t.zero_grad();
      shard_loss[s] = run(r, buffers_[s], batch, shard_range(batch.size(), shards, s), &head_in_, &head_grad_);
    });
    // The head's gradient over the whole batch at once (its input and output gradient per
    // example were kept by run()); the other tensors: deterministic reduction in shard order.
    // In fixed row blocks (independent of the thread count), in parallel.
    const Eigen::Index hp = net.head.out(), block = (hp + kBlocks - 1) / kBlocks;
    pool.run(static_cast<std::size_t>(kBlocks), [&](std::size_t i) {
      const Eigen::Index r0 = static_cast<Eigen::Index>(i) * block, nr = std::min(block, hp - r0);
      if (nr <= 0) return;
      net.head.W.grad.middleRows(r0, nr).noalias() = head_grad_.middleRows(r0, nr) * head_in_.transpose();
    });
    net.head.b.grad = head_grad_.rowwise().sum();
    auto master = net.parameters();
    std::vector<std::vector<nn::NamedTensor>> rp;
    for (auto& r : replicas_) rp.push_back(r.parameters());
    const std::size_t heads = 2;  // parameters(): ..., head.W, head.b
    BatchLoss total;
    for (int s = 0; s < shards; ++s) {
      total.loss += shard_loss[static_cast<std::size_t>(s)].loss;
      total.accuracy += shard_loss[static_cast<std::size_t>(s)].accuracy;
    }
    total.loss /= static_cast<double>(batch.size());
    total.accuracy /= static_cast<double>(batch.size());
    // The shard sums, the norm and Adam run over fixed chunks of every tensor (the same chunks for
    // any thread count; partial norms summed in chunk order).
    if (chunks_.empty())
      for (std::size_t k = 0; k < master.size(); ++k)
        for (Eigen::Index b = 0; b < master[k].tensor->grad.size(); b += kChunk)
          chunks_.push_back({k, b, std::min<Eigen::Index>(kChunk, master[k].tensor->grad.size() - b)});
    const std::vector<Chunk>& chunks = chunks_;
    partial_.assign(chunks.size(), 0.0);
    std::vector<double>& partial = partial_;
    pool.run(chunks.size(), [&](std::size_t i) {
      const Chunk& ch = chunks[i];
      auto g = Eigen::Map<Eigen::VectorXf>(master[ch.tensor].tensor->grad.data() + ch.begin, ch.size);
      if (ch.tensor + heads < master.size()) {
        auto shard = [&](int s) {
          return Eigen::Map<const Eigen::VectorXf>(
              rp[static_cast<std::size_t>(s)][ch.tensor].tensor->grad.data() + ch.begin, ch.size);
        };
        g = shard(0);
        for (int s = 1; s < shards; ++s) g += shard(s);
      }
      partial[i] = g.cast<double>().squaredNorm();
    });
    double sq = 0.0;
    for (double v : partial) sq += v;
    total.grad_norm = std::sqrt(sq);
    CLUTTEREST_CHECK(std::isfinite(total.grad_norm), "trainer: the batch gradient is not finite");
    if (settings.clip_norm > 0.0f && total.grad_norm > settings.clip_norm) {
      const float f = static_cast<float>(settings.clip_norm / total.grad_norm);
      for (auto& p : master) p.tensor->grad *= f;
    }
    ++t_;
    const nn::AdamStepConstants c = nn::adam_step_constants(settings.adam, t_);
    pool.run(chunks.size(), [&](std::size_t i) {
      const Chunk& ch = chunks[i];
      nn::Tensor& p = *master[ch.tensor].tensor;
      nn::adam_update(p.value.data() + ch.begin, p.grad.data() + ch.begin, m_[ch.tensor].data() + ch.begin,
                      v_[ch.tensor].data() + ch.begin, static_cast<std::size_t>(ch.size), settings.adam, c);
    });
    return total;
  }

  /// Loss of the current network on `batch` (no update).
  BatchLoss evaluate(const std::vector<const TrainingExample*>& batch) const {
    CLUTTEREST_CHECK(!batch.empty(), "trainer: empty batch");
    const int shards = std::min<int>(settings.shards, static_cast<int>(batch.size()));
    std::vector<BatchLoss> shard_loss(static_cast<std::size_t>(shards));
    nn::HyperNetwork& n = const_cast<nn::HyperNetwork&>(net);  // forward only; no grads touched
    std::vector<TrainerShardBuffers> work(static_cast<std::size_t>(shards));
    parallel_for(static_cast<std::size_t>(shards), settings.threads,
                 [&](std::size_t s) { shard_loss[s] = run(n, work[s], batch, shard_range(batch.size(), shards, s)); });
    BatchLoss total;
    for (const auto& l : shard_loss) {
      total.loss += l.loss;
      total.accuracy += l.accuracy;
    }
    total.loss /= static_cast<double>(batch.size());
    total.accuracy /= static_cast<double>(batch.size());
    return total;
  }

  /// Checkpoint: network values, Adam moments and step count (raw floats, this machine's order).
  void save_checkpoint(const std::string& path) const {
    std::ofstream f(path, std::ios::binary);
    CLUTTEREST_CHECK(f.good(), "trainer: cannot write checkpoint '" + path + "'");
    const char magic[8] = {'C', 'L', 'T', 'C', 'K', 'P', 'T', '1'};
    f.write(magic, 8);
    f.write(reinterpret_cast<const char*>(&t_), sizeof(t_));
    auto params = const_cast<nn::HyperNetwork&>(net).parameters();
    const std::uint64_t n = params.size();
    f.write(reinterpret_cast<const char*>(&n), sizeof(n));
    for (std::size_t k = 0; k < params.size(); ++k) {
      for (const nn::Matrix* m : {static_cast<const nn::Matrix*>(&params[k].tensor->value), &m_[k], &v_[k]}) {
        const std::uint64_t sz = static_cast<std::uint64_t>(m->size());
        f.write(reinterpret_cast<const char*>(&sz), sizeof(sz));
        f.write(reinterpret_cast<const char*>(m->data()), static_cast<std::streamsize>(sz * sizeof(float)));
      }
    }
    CLUTTEREST_CHECK(f.good(), "trainer: writing checkpoint '" + path + "' failed");
  }

  /// Restores a checkpoint written by save_checkpoint for the same architecture.
  void load_checkpoint(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    CLUTTEREST_CHECK(f.good(), "trainer: cannot read checkpoint '" + path + "'");
    char magic[8];
    f.read(magic, 8);
    CLUTTEREST_CHECK(f.good() && std::string(magic, 8) == "CLTCKPT1",
                     "trainer: '" + path + "' is not a clutterest checkpoint");
    long t = 0;
    f.read(reinterpret_cast<char*>(&t), sizeof(t));
    auto params = net.parameters();
    std::uint64_t n = 0;
    f.read(reinterpret_cast<char*>(&n), sizeof(n));
    CLUTTEREST_CHECK(f.good() && n == params.size(), "trainer: checkpoint '" + path + "' has a different architecture");
    for (std::size_t k = 0; k < params.size(); ++k) {
      for (nn::Matrix* m : {&params[k].tensor->value, &m_[k], &v_[k]}) {
        std::uint64_t sz = 0;
        f.read(reinterpret_cast<char*>(&sz), sizeof(sz));
        CLUTTEREST_CHECK(f.good() && sz == static_cast<std::uint64_t>(m->size()),
                         "trainer: checkpoint '" + path + "' does not match tensor '" + params[k].name + "'");
        f.read(reinterpret_cast<char*>(m->data()), static_cast<std::streamsize>(sz * sizeof(float)));
      }
    }
    CLUTTEREST_CHECK(f.good(), "trainer: checkpoint '" + path + "' is truncated");
    t_ = t;
  }

 private:
  static std::pair<std::size_t, std::size_t> shard_range(std::size_t n, int shards, std::size_t s) {
    const std::size_t S = static_cast<std::size_t>(shards);
    return {n * s / S, n * (s + 1) / S};
  }

  static void copy_values(const nn::HyperNetwork& from, nn::HyperNetwork& to) {
    auto a = const_cast<nn::HyperNetwork&>(from).parameters();
    auto b = to.parameters();
    for (std::size_t k = 0; k + 2 < a.size(); ++k) b[k].tensor->value = a[k].tensor->value;  // not the head
  }

  // Forward over batch[range]; returns summed stats. Training (head buffers given): backward
  // into r's encoder and trunk grads, the head's input and dL/dparams into the buffers' columns.
  BatchLoss run(nn::HyperNetwork& r, TrainerShardBuffers& w, const std::vector<const TrainingExample*>& batch,
                std::pair<std::size_t, std::size_t> range, nn::Matrix* head_in = nullptr,
                nn::Matrix* head_grad = nullptr) const {
    const bool train = head_in != nullptr && head_grad != nullptr;
    const auto [lo, hi] = range;
    const int channels = r.input_channels();
    Eigen::Index total = 0;
    std::vector<Eigen::Index> offsets{0};
    for (std::size_t i = lo; i < hi; ++i) {
      const TrainingExample& e = *batch[i];
      CLUTTEREST_CHECK(e.input.rows() == channels && e.input.cols() > 0 && e.input.allFinite(),
                       "trainer: example input must be " + std::to_string(channels) + " x N (N > 0), finite");
      CLUTTEREST_CHECK(e.queries.cols() > 0 && e.labels.size() == e.queries.cols(),
                       "trainer: example needs queries with one label each");
      total += e.input.cols();
      offsets.push_back(total);
    }
    w.X.resize(channels, total);
    for (std::size_t i = lo; i < hi; ++i) w.X.middleCols(offsets[i - lo], batch[i]->input.cols()) = batch[i]->input;
    // The encoder and the trunk of `r`, the head of the master network (replicas do not copy it).
    nn::HyperNetworkCache& cache = w.cache;
    r.features(w.X, offsets, cache, settings.encoder_kernel);
    net.head.forward(cache.trunk.back(), w.params);
    const nn::Matrix& params = w.params;
    nn::Matrix& dparams = w.dparams;
    if (train) dparams.setZero(params.rows(), params.cols());
    nn::ImplicitCache& ic = w.implicit;
    Eigen::RowVectorXf& dlogit = w.dlogit;
    const nn::ImplicitArchitecture& ia = r.architecture.implicit;
    const bool fused = settings.implicit_kernel && nn::kernel::supports(ia);
    BatchLoss out;
    for (std::size_t i = lo; i < hi; ++i) {
      const Eigen::Index b = static_cast<Eigen::Index>(i - lo);
      const TrainingExample& e = *batch[i];
      if (fused) {
        const BatchLoss l =
            run_kernel(ia, w, e, params.col(b).data(), batch.size(), train ? dparams.col(b).data() : nullptr);
        out.loss += l.loss;
        out.accuracy += l.accuracy;
        continue;
      }
      nn::implicit_forward(r.architecture.implicit, params.col(b).data(), e.queries, ic);
      const auto [l, acc] = detail::bce_on_logits(ic.logit, e.labels, settings.positive_weight,
                                                  static_cast<double>(batch.size()), train ? &dlogit : nullptr);
      out.loss += l;
      out.accuracy += acc;
      if (train)
        nn::implicit_backward(r.architecture.implicit, params.col(b).data(), ic, dlogit, dparams.col(b).data(),
                              nullptr);
    }
    if (train) {
      // This shard owns columns [lo, hi) of the head buffers; step() reduces them.
      const Eigen::Index c0 = static_cast<Eigen::Index>(lo), nc = static_cast<Eigen::Index>(hi - lo);
      head_in->middleCols(c0, nc) = cache.trunk.back();
      head_grad->middleCols(c0, nc) = dparams;
      r.backward_features(cache, net.head.W.value.transpose() * dparams);
    }
    return out;
  }

  // One example through the fused kernel: logits, the BCE, and (dparams non-null) dL/dparams
  // accumulated into dparams. The shard's buffers grow to the largest example and stay.
  BatchLoss run_kernel(const nn::ImplicitArchitecture& ia, TrainerShardBuffers& w, const TrainingExample& e,
                       const float* params, std::size_t batch, float* dparams) const {
    using B = nn::kernel::TrainBest;
    if (w.packed)
      nn::kernel::repack(*w.packed, ia, params);
    else
      w.packed.emplace(ia, params);
    const Eigen::Index q = e.queries.cols();
    if (w.logits.size() < static_cast<std::size_t>(q)) {
      w.logits.resize(static_cast<std::size_t>(q));
      w.dlogits.resize(static_cast<std::size_t>(q));
    }
    nn::kernel::train_forward<B>(*w.packed, e.queries.data(), q, w.kernel, w.logits.data());
    const auto [l, acc] = detail::bce_on_logits(w.logits.data(), q, e.labels, settings.positive_weight,
                                                static_cast<double>(batch), dparams ? w.dlogits.data() : nullptr);
    if (dparams) nn::kernel::train_backward<B>(*w.packed, params, w.dlogits.data(), q, w.kernel, dparams);
    BatchLoss out;
    out.loss = l;
    out.accuracy = acc;
    return out;
  }

  static constexpr int kBlocks = 8;              // row blocks of the head's gradient product
  static constexpr Eigen::Index kChunk = 65536;  // elements per chunk of the reduction and Adam
  struct Chunk {
    std::size_t tensor = 0;
    Eigen::Index begin = 0, size = 0;
  };
  std::vector<nn::Matrix> m_, v_;
  std::vector<Chunk> chunks_;    // fixed by the architecture
  std::vector<double> partial_;  // per chunk: squared norm of the batch gradient
  std::vector<TrainerShardBuffers> buffers_;
  nn::Matrix head_in_, head_grad_;  // per example of the batch: the head's input, dL/dparams
  long t_ = 0;
  std::vector<nn::HyperNetwork> replicas_;
  ThreadPoolSlot pool_;  // step()'s workers, kept across steps
};

}  // namespace clutterest
