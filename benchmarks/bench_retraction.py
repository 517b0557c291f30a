"""Micro-benchmark of the control-loop queries: retraction_point (eq 7) and shortest_path (§IV.B).

Prints median and p99 per call [µs], each with a ratio against a plain numpy/scipy peer timed in the
same run on the same data, so numbers from different machines can be compared by their ratios:

* retraction_point (3-D)      vs ``np.argmax`` over a precomputed array of N floats (the floor of
  any exact argmax), and vs a straightforward numpy f_δ + argmax (what the fast kernel replaces);
* retraction_point (planar)   vs ``np.argmax`` over an array the size of the layer;
* shortest_path               vs a bare full ``scipy.sparse.csgraph.dijkstra`` call on the cached graph
  (for p_r → p_f of the same requests, the controller's use, and for random cell pairs).

Usage::

    python benchmarks/bench_retraction.py                      # synthetic 64×64×32 grid, 10 mm, ~10k cells
    python benchmarks/bench_retraction.py --grid grids/left.npz
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.sparse.csgraph import dijkstra

from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.grid_path import shortest_path
from wbc_kick.reach.retraction import DEFAULT_DELTA, retraction_point


def synthetic_grid(resolution: float = 0.01) -> ReachableGrid:
    """A 64×64×32 box with an ellipsoid of ~10k reachable cells, minus a column where the support leg is."""
    i, j, k = np.meshgrid(np.arange(64), np.arange(64), np.arange(32), indexing="ij")
    ellipsoid = ((i - 32) / 20.0) ** 2 + ((j - 32) / 16.0) ** 2 + ((k - 12) / 8.0) ** 2 <= 1.0
    support_leg = ((i - 30) ** 2 + (j - 22) ** 2 <= 25) & (k >= 4)
    return ReachableGrid(
        occupancy=ellipsoid & ~support_leg,
        origin=np.array([-0.30, -0.22, -0.02]),
        resolution=resolution,
        stage="kinematic",
        foot="left",
        model_hash="synthetic",
        generator_version="bench",
        meta={"source": "benchmarks/bench_retraction.py"},
    )


def time_calls(calls: list[Callable[[], object]]) -> NDArray[np.float64]:
    """Per-call wall time [µs] of each callable, after one untimed warm-up pass."""
    for call in calls[: min(len(calls), 20)]:
        call()
    samples = np.empty(len(calls))
    for n, call in enumerate(calls):
        start = time.perf_counter_ns()
        call()
        samples[n] = (time.perf_counter_ns() - start) * 1e-3
    return samples


def naive_argmax(points: NDArray[np.float64], p_h: NDArray[np.float64], v_h: NDArray[np.float64], delta: float) -> int:
    """Eq 6–7 written the obvious numpy way, for comparison."""
    offset = p_h - points
    distance = np.linalg.norm(offset, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = np.where(distance > 1e-12, (offset @ v_h) / distance, -1.0)
    return int(np.argmax((1.0 - delta) * distance + delta * 0.5 * (1.0 + cosine)))


def report(name: str, samples: NDArray[np.float64], peers: dict[str, NDArray[np.float64]]) -> None:
    median, p99 = np.median(samples), np.percentile(samples, 99)
    ratios = ", ".join(f"{median / np.median(peer):.1f}× {peer_name}" for peer_name, peer in peers.items())
    print(f"{name:<28} median {median:8.1f} µs   p99 {p99:8.1f} µs   ({ratios})")
    for peer_name, peer in peers.items():
        print(f"  peer {peer_name:<23} median {np.median(peer):8.1f} µs   p99 {np.percentile(peer, 99):8.1f} µs")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grid", type=Path, help="a grid .npz written by ReachableGrid.save (default: synthetic)")
    parser.add_argument("--repeats", type=int, default=5000, help="timed retraction calls (default 5000)")
    parser.add_argument("--paths", type=int, default=300, help="timed shortest_path calls (default 300)")
    parser.add_argument("--planar-height", type=float, default=0.0325, help="height of the planar case [m]")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    grid = ReachableGrid.load(args.grid) if args.grid else synthetic_grid()
    rng = np.random.default_rng(args.seed)
    points = grid.reachable_points
    count = grid.reachable_count
    source = "synthetic" if args.grid is None else str(args.grid)
    print(f"grid: {source}  shape {grid.shape}  res {grid.resolution * 1e3:.0f} mm  reachable cells {count}")
    if count == 0:
        raise SystemExit("the grid has no reachable cell; nothing to benchmark")

    started = time.perf_counter()
    _ = grid.quadratic_features, grid.z_slices, grid.flat_index
    print(f"one-off caches (features, layers, lookup): {(time.perf_counter() - started) * 1e3:.1f} ms")
    started = time.perf_counter()
    graph = grid.graph
    print(f"one-off 26-neighbour graph: {(time.perf_counter() - started) * 1e3:.1f} ms, {graph.nnz} directed edges")

    # Targets: reachable points with a small offset, directions in the ground plane ±60° about +x.
    targets = points[rng.integers(0, count, args.repeats)] + rng.normal(0.0, 0.003, (args.repeats, 3))
    angles = rng.uniform(-np.pi / 3, np.pi / 3, args.repeats)
    directions = np.stack([np.cos(angles), np.sin(angles), np.zeros(args.repeats)], axis=1)
    delta = DEFAULT_DELTA

    pairs_pv = list(zip(targets, directions, strict=True))
    full = time_calls([partial(retraction_point, grid, p, v, delta) for p, v in pairs_pv])
    scores = rng.random(count)
    argmax_peer = time_calls([partial(np.argmax, scores)] * args.repeats)
    naive_peer = time_calls([partial(naive_argmax, points, p, v, delta) for p, v in pairs_pv])
    report("retraction_point 3-D", full, {"np.argmax(N)": argmax_peer, "naive numpy f_δ": naive_peer})

    layer = min(grid.shape[2] - 1, max(0, grid.rounded_index(0.0, 0.0, args.planar_height)[2]))
    layer_size = grid.z_slices[layer].ids.size
    planar = time_calls([partial(retraction_point, grid, p, v, delta, args.planar_height) for p, v in pairs_pv])
    layer_scores = rng.random(max(layer_size, 1))
    layer_peer = time_calls([partial(np.argmax, layer_scores)] * args.repeats)
    report(f"retraction_point planar ({layer_size})", planar, {"np.argmax(layer)": layer_peer})

    # The controller's use: from the retraction point to the foot target of the same request.
    kicks = [(retraction_point(grid, p, v, delta).point, p) for p, v in pairs_pv[: args.paths]]
    kick_calls = time_calls([partial(shortest_path, grid, a, b) for a, b in kicks])
    kick_sources = [grid.nearest_reachable(a, grid.resolution * 2) for a, _ in kicks]
    kick_peer = time_calls(
        [
            partial(dijkstra, graph, directed=True, indices=int(grid.flat_index[s]), return_predecessors=True)
            for s in kick_sources
            if s is not None
        ]
    )
    report("shortest_path p_r → p_f", kick_calls, {"bare csgraph.dijkstra": kick_peer})

    pairs = rng.integers(0, count, (args.paths, 2))
    path_calls = time_calls([partial(shortest_path, grid, points[a], points[b]) for a, b in pairs])
    dijkstra_peer = time_calls(
        [partial(dijkstra, graph, directed=True, indices=int(a), return_predecessors=True) for a, _ in pairs]
    )
    report("shortest_path random pairs", path_calls, {"bare csgraph.dijkstra": dijkstra_peer})
    lengths = [shortest_path(grid, a, b).length_m for a, b in kicks]
    print(f"  p_r → p_f path length median {np.median(lengths) * 100:.1f} cm")


if __name__ == "__main__":
    main()
