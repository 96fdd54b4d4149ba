#!/usr/bin/python3
"""PyTorch reference of one training step (BENCHMARKS.md, "## Training").

The same networks as `bench_train` (estimate/model_io.hpp): a PointNet encoder (per-point dense +
ReLU, max-pool per object), a dense + ReLU trunk, a linear head that emits the parameters of one
implicit MLP 3-32-32-32-1 per object (x_l = (x_{l-1} W_l) * s_l + b_l, LeakyReLU 0.2, sigmoid at
the end), weighted BCE on the logits of the labelled queries, Adam (lr 1e-4). Batch 32; the point
and query counts are those `bench_train` reports in its `points` and `queries` counters. Random
inputs and labels (the arithmetic does not depend on their values). Prints time per step,
samples/s and GFLOP/s with the FLOP count of bench_train (forward multiply-adds x 2, backward =
2 x forward), one and two threads.

PyTorch's GEMMs go through the system BLAS (Debian: the reference BLAS unless OpenBLAS,
`libopenblas0-pthread`, is installed). Each thread count runs in its own process: PyTorch's own
thread pool gets the threads, OpenBLAS runs single-threaded inside it (two pools on two cores
oversubscribe them), and glibc gets the heap settings bench_train uses (mallopt: large blocks
from the heap, no trimming), without which every fresh tensor is mapped and faulted in anew
(measured: 4-5x slower elementwise operations on this machine).

usage: /usr/bin/python3 benchmarks/torch_train_reference.py [--steps 20] [--threads 1,2] [--blas-threads 1]
"""
import argparse
import os
import subprocess
import sys
import time

if __name__ == "__main__" and "--one" in sys.argv:  # a child: one thread count (the parent sets
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # OpenBLAS's threads, --blas-threads)
import torch  # noqa: E402

NETWORKS = {
    # name: (input channels, encoder widths, trunk widths, points, queries)
    "shape": (4, [64, 128, 256], [256], 384, 1536),
    "scale": (4, [32, 64, 128], [128], 384, 256),
}
IMPLICIT = [3, 32, 32, 32, 1]
SLOPE = 0.2


def implicit_parameter_count():
    return sum((i + 2) * o for i, o in zip(IMPLICIT[:-1], IMPLICIT[1:]))


class HyperNetwork(torch.nn.Module):
    def __init__(self, channels, encoder, trunk):
        super().__init__()
        layers, c = [], channels
        for w in encoder:
            layers.append(torch.nn.Linear(c, w))
            c = w
        self.encoder = torch.nn.ModuleList(layers)
        layers = []
        for w in trunk:
            layers.append(torch.nn.Linear(c, w))
            c = w
        self.trunk = torch.nn.ModuleList(layers)
        self.head = torch.nn.Linear(c, implicit_parameter_count())

    def forward(self, points, queries):
        # points: B x N x C, queries: B x Q x 3 -> logits B x Q
        h = points
        for layer in self.encoder:
            h = torch.relu(layer(h))
        f = h.max(dim=1).values
        for layer in self.trunk:
            f = torch.relu(layer(f))
        params = self.head(f)
        x, o, last = queries, 0, len(IMPLICIT) - 2
        for l, (i, w) in enumerate(zip(IMPLICIT[:-1], IMPLICIT[1:])):
            W = params[:, o:o + i * w].reshape(-1, i, w)  # row-major in x out, as ours
            o += i * w
            s = params[:, o:o + w].unsqueeze(1)
            o += w
            b = params[:, o:o + w].unsqueeze(1)
            o += w
            x = torch.bmm(x, W) * s + b
            if l < last:
                x = torch.nn.functional.leaky_relu(x, SLOPE)
        return x.squeeze(2)


def forward_flop(channels, encoder, trunk, points, queries):
    f, c = 0.0, channels
    for w in encoder:
        f += 2.0 * points * c * w
        c = w
    for w in trunk:
        f += 2.0 * c * w
        c = w
    f += 2.0 * c * implicit_parameter_count()
    per_query = sum(2.0 * i * o for i, o in zip(IMPLICIT[:-1], IMPLICIT[1:]))
    return f + per_query * queries


def measure(name, threads, steps, batch):
    channels, encoder, trunk, points, queries = NETWORKS[name]
    torch.set_num_threads(threads)
    torch.manual_seed(1)
    net = HyperNetwork(channels, encoder, trunk)
    opt = torch.optim.Adam(net.parameters(), lr=1e-4, betas=(0.9, 0.999), eps=1e-8)
    pts = torch.randn(batch, points, channels)
    q = torch.rand(batch, queries, 3) * 1.2 - 0.6
    y = (torch.rand(batch, queries) > 0.5).float()
    loss_fn = torch.nn.BCEWithLogitsLoss()

    def step():
        opt.zero_grad(set_to_none=False)
        loss = loss_fn(net(pts, q), y)
        loss.backward()
        opt.step()

    for _ in range(3):
        step()
    t0 = time.perf_counter()
    for _ in range(steps):
        step()
    dt = (time.perf_counter() - t0) / steps
    flop = 3.0 * forward_flop(channels, encoder, trunk, points, queries) * batch
    print(f"torch_train_step_{name}/threads:{threads}  {dt * 1e3:8.1f} ms/step  "
          f"{batch / dt:8.0f} samples/s  {flop / dt * 1e-9:6.1f} GFLOP/s")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--blas-threads", type=int, default=1,
                    help="OpenBLAS's own threads inside each PyTorch thread (default 1)")
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one is not None:
        for name in NETWORKS:
            measure(name, args.one, args.steps, args.batch)
        return
    blas = "OpenBLAS" if "openblas" in os.path.realpath("/usr/lib/x86_64-linux-gnu/libblas.so.3") else "system"
    print(f"PyTorch {torch.__version__} ({blas} BLAS, {args.blas_threads} BLAS thread(s)), batch {args.batch}, "
          "wall time per step")
    env = dict(os.environ, MALLOC_MMAP_THRESHOLD_=str(512 << 20), MALLOC_TRIM_THRESHOLD_=str(1 << 30),
               OPENBLAS_NUM_THREADS=str(args.blas_threads))
    for t in args.threads.split(","):
        subprocess.run([sys.executable, __file__, "--steps", str(args.steps), "--batch", str(args.batch),
                        "--one", t], check=True, env=env)


if __name__ == "__main__":
    main()
