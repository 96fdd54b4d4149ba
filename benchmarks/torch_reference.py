#!/usr/bin/python3
"""PyTorch reference of the proposal refinement (BENCHMARKS.md, "## Proposal refinement").

Reads the case written by `bench_refine --export=DIR`:
  DIR/model.clt    model file (docs/model-format.md), network "shape"
  DIR/partial.f32  the partial cloud fed to the hyper-network (3 x N)
  DIR/initial.f32  the initial proposals (3 x 16384)
  DIR/refined.f32  clutterest's proposals after 20 Adam iterations (3 x 16384)
(matrices: u32 rows, u32 cols, float32 column-major). Runs the same hyper-network and the same
refinement (Adam lr 0.1 on L = sum |1 - g|, 20 iterations, clamp to [-0.6, 0.6]^3 after each
step) on one thread, prints its time per object and the largest difference between its refined
proposals and ours.

usage: /usr/bin/python3 benchmarks/torch_reference.py DIR [--iterations 20] [--repeats 3]
"""
import argparse
import struct
import sys
import time

import numpy as np
import torch

MAGIC = bytes([0x43, 0x4C, 0x54, 0x52, 0x4D, 0x4F, 0x44, 0x1A])


def fnv1a64(data):
    h = 0xCBF29CE484222325
    # numpy-free but fast enough for a few MB: process in Python ints
    for c in data:
        h = ((h ^ c) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


class Reader:
    def __init__(self, b):
        self.b, self.p = b, 0

    def u32(self):
        v = struct.unpack_from("<I", self.b, self.p)[0]
        self.p += 4
        return v

    def f32(self):
        v = struct.unpack_from("<f", self.b, self.p)[0]
        self.p += 4
        return v

    def str(self):
        n = self.u32()
        s = self.b[self.p:self.p + n].decode()
        self.p += n
        return s

    def ints(self):
        return [self.u32() for _ in range(self.u32())]

    def floats(self, n):
        a = np.frombuffer(self.b, dtype="<f4", count=n, offset=self.p)
        self.p += 4 * n
        return a


def load_model(path, check=True):
    b = open(path, "rb").read()
    if b[:8] != MAGIC:
        sys.exit(f"{path}: bad magic")
    version, _, payload = struct.unpack_from("<IIQ", b, 8)
    if version != 1:
        sys.exit(f"{path}: unsupported version {version}")
    if len(b) != 32 + payload:
        sys.exit(f"{path}: truncated or corrupted")
    if check and struct.unpack_from("<Q", b, 24 + payload)[0] != fnv1a64(b[:24 + payload]):
        sys.exit(f"{path}: checksum mismatch")
    r = Reader(b[24:24 + payload])
    meta = {r.str(): r.str() for _ in range(r.u32())}
    nets = {}
    for _ in range(r.u32()):
        name = r.str()
        arch = dict(in_channels=r.u32(), encoder=r.ints(), trunk=r.ints(), implicit=r.ints(),
                    slope=r.f32())
        tensors = {}
        for _ in range(r.u32()):
            tname = r.str()
            rows, cols = r.u32(), r.u32()
            # column-major rows x cols -> torch (rows, cols)
            tensors[tname] = torch.from_numpy(r.floats(rows * cols).reshape(cols, rows).T.copy())
        nets[name] = (arch, tensors)
    return meta, nets


def read_matrix(path):
    b = open(path, "rb").read()
    rows, cols = struct.unpack_from("<II", b, 0)
    return np.frombuffer(b, dtype="<f4", count=rows * cols, offset=8).reshape(cols, rows)  # (cols, rows)


def hyper_forward(arch, t, points):  # points: (N, C)
    h = points
    for k in range(len(arch["encoder"])):
        h = torch.relu(h @ t[f"encoder.{k}.W"].T + t[f"encoder.{k}.b"][:, 0])
    f = h.max(dim=0).values
    for k in range(len(arch["trunk"])):
        f = torch.relu(t[f"trunk.{k}.W"] @ f + t[f"trunk.{k}.b"][:, 0])
    return t["head.W"] @ f + t["head.b"][:, 0]


def implicit_layers(widths, params):
    layers, o = [], 0
    for i, j in zip(widths[:-1], widths[1:]):
        W = params[o:o + i * j].reshape(i, j)  # row-major in x out
        o += i * j
        s = params[o:o + j]
        o += j
        b = params[o:o + j]
        o += j
        layers.append((W.clone(), s.clone(), b.clone()))
    return layers


def implicit(layers, slope, x):  # x: (N, 3) -> (N,)
    for k, (W, s, b) in enumerate(layers):
        x = (x @ W) * s + b
        if k + 1 < len(layers):
            x = torch.nn.functional.leaky_relu(x, slope)
    return torch.sigmoid(x)[:, 0]


def refine(layers, slope, initial, iterations, lo=-0.6, hi=0.6):
    x = initial.clamp(lo, hi).requires_grad_(True)  # clamped initially and after every step
    opt = torch.optim.Adam([x], lr=0.1)
    for _ in range(iterations):
        opt.zero_grad()
        g = implicit(layers, slope, x)
        loss = (1.0 - g).abs().sum()  # Eq. (5)
        loss.backward()
        opt.step()
        with torch.no_grad():
            x.clamp_(lo, hi)
    return x.detach()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--iterations", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    torch.set_num_threads(1)
    _, nets = load_model(f"{a.dir}/model.clt")
    arch, t = nets["shape"]
    partial = torch.from_numpy(read_matrix(f"{a.dir}/partial.f32").copy())
    initial = torch.from_numpy(read_matrix(f"{a.dir}/initial.f32").copy())
    ours = torch.from_numpy(read_matrix(f"{a.dir}/refined.f32").copy())
    with torch.no_grad():
        params = hyper_forward(arch, t, partial)
    layers = implicit_layers(arch["implicit"], params)
    n = initial.shape[0]
    best, best_wall = float("inf"), float("inf")
    for _ in range(a.repeats):
        t0, w0 = time.process_time(), time.perf_counter()
        refined = refine(layers, arch["slope"], initial, a.iterations)
        best = min(best, time.process_time() - t0)
        best_wall = min(best_wall, time.perf_counter() - w0)
    rate = n * a.iterations / best
    print(f"torch {torch.__version__}, 1 thread: {best * 1e3:.1f} ms CPU ({best_wall * 1e3:.1f} ms wall) "
          f"per object ({n} proposals x {a.iterations} Adam iterations), "
          f"{rate / 1e6:.3f} M proposal-iterations/s (CPU time)")

    def report(name, x, y):
        d = (x - y).abs().max(dim=1).values
        print(f"largest |{name}| over refined proposals: {d.max().item():.3g}; median {d.median().item():.3g}; "
              f"{int((d > 1e-4).sum())} of {n} proposals differ by > 1e-4")

    report("torch - clutterest", refined, ours)
    # How much of that is float32 itself: the same refinement in float64.
    layers64 = [tuple(v.double() for v in layer) for layer in layers]
    refined64 = refine(layers64, arch["slope"], initial.double(), a.iterations)
    report("torch float32 - torch float64", refined.double(), refined64)
    report("clutterest - torch float64", ours.double(), refined64)


if __name__ == "__main__":
    main()
