"""Measurements behind the surface I/O choices: closest points, samplers, DTS ranges, render speed.

Run from the repository root with ``../shared/data`` present (or ``MOSAICIST_SHARED_DATA`` set):

    PYTHONPATH=$PWD python benchmarks/surface_io.py [closest|sampling|dts|render ...]

Timings are medians of three runs in one process.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import trimesh

from mosaic2d.sampling import blue_noise
from surface.mesh import closest_point, load_mesh, smooth_normals
from surface.render import render
from surface.sampling import initial_points, spacing_quality
from surface.sizing import curvature_magnitude, density, desired_tile_size, smooth_vertex_field
from surface.tilemesh import plane_frame
from surface.export import tile_colours

DATA = Path(os.environ.get("MOSAICIST_SHARED_DATA", Path(__file__).resolve().parents[2] / "shared" / "data"))
MESHES = DATA / "meshes"


def median_time(fn, repeats: int = 3):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def bench_closest() -> None:
    mesh = load_mesh(MESHES / "stanford_bunny.obj")
    rng = np.random.default_rng(0)
    edge = mesh.edges_unique_length.mean()
    queries = mesh.sample(5000, seed=1) + rng.normal(size=(5000, 3)) * edge
    closest_point(mesh, queries[:10])  # build the KD-tree once
    ours_t, (closest, _, _) = median_time(lambda: closest_point(mesh, queries))
    line = f"closest_point, bunny ({len(mesh.faces)} faces), 5000 queries within ~1 edge: ours {ours_t:.3f} s"
    try:
        import rtree  # noqa: F401  (trimesh.proximity needs it; not a project dependency)

        copy = mesh.copy()
        trimesh.proximity.closest_point(copy, queries[:10])
        theirs_t, (c2, d2, _) = median_time(lambda: trimesh.proximity.closest_point(copy, queries))
        ours_d = np.linalg.norm(closest - queries, axis=1)
        worse = int((d2 > ours_d * (1 + 1e-9) + 1e-15).sum())
        better = int((ours_d > d2 * (1 + 1e-9) + 1e-15).sum())
        line += (f", trimesh.proximity {theirs_t:.3f} s (x{theirs_t / ours_t:.1f});"
                 f" trimesh farther on {worse}, ours farther on {better} queries")
    except ImportError:
        line += " (install rtree to time trimesh.proximity.closest_point)"
    print(line)
    sub = queries[:100]
    _, naive_d, _ = trimesh.proximity.closest_point_naive(mesh, sub)
    ours_d = np.linalg.norm(closest_point(mesh, sub)[0] - sub, axis=1)
    print(f"  against brute force on 100 queries: max relative difference {np.max(np.abs(ours_d - naive_d) / naive_d):.1e}")


def _quality_row(name, mesh, seconds, points, face, bary, dens=None) -> None:
    q = spacing_quality(mesh, points, face, bary, dens)
    print(f"  {name:44s} n={q['n']:5d}  {seconds:6.2f} s  min {q['min']:.2f}  p5 {q['p5']:.2f}  median {q['median']:.2f}")


def bench_sampling(n: int = 2000) -> None:
    import igl

    mesh = load_mesh(MESHES / "stanford_bunny.obj")
    print(f"samplers on the bunny, n = {n}: nearest-neighbour distance / ideal spacing sqrt(area / n)")
    t, (p, f, b) = median_time(lambda: initial_points(mesh, n, rng=1))
    _quality_row("ours: stochastic Lloyd (initial_points)", mesh, t, p, f, b)

    def fixed_lloyd():
        rng = np.random.default_rng(1)
        pts, fi = trimesh.sample.sample_surface(mesh, 30 * n, seed=1)
        return closest_point(mesh, blue_noise(pts, n, rng, iterations=20))
    t, (p, f, b) = median_time(fixed_lloyd)
    _quality_row("mosaic2d blue_noise on 30n fixed samples", mesh, t, p, f, b)
    for label, radius in (("default radius", None), ("radius 0.8 ideal", 0.8 * np.sqrt(mesh.area / n))):
        t, (pts, _) = median_time(lambda: trimesh.sample.sample_surface_even(mesh, n, radius=radius, seed=1))
        p, f, b = closest_point(mesh, pts)
        _quality_row(f"trimesh sample_surface_even, {label}", mesh, t, p, f, b)
    vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces, dtype=np.int64)
    for ratio in (0.8, 0.75):
        r = ratio * np.sqrt(mesh.area / n)
        t, (bary, fi, pts) = median_time(lambda: igl.blue_noise(vertices, faces, r))
        _quality_row(f"igl.blue_noise, radius {ratio} ideal", mesh, t, pts, fi, bary)
    dens = density(desired_tile_size(mesh))
    t, (p, f, b) = median_time(lambda: initial_points(mesh, n, dens, rng=1))
    _quality_row("ours with the DTS density (density-normalised)", mesh, t, p, f, b, dens)


def bench_dts() -> None:
    print("DTS = (|kappa| sqrt(A) + 1)^-0.6 (unit-area normalisation); 'rough' = std(DTS - one-ring mean) / std(DTS)")
    print(f"  {'mesh':22s} {'smooth':>6s} {'min':>6s} {'p5':>6s} {'p50':>6s} {'p95':>6s} {'max':>6s} {'p95/p5':>6s} {'rough':>6s}")
    for path in sorted(MESHES.glob("*.obj")):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mesh = load_mesh(path)
        kappa = curvature_magnitude(mesh)
        for rounds in (0, 2):
            d = desired_tile_size(mesh, kappa, smooth=rounds)
            rough = np.std(d - smooth_vertex_field(mesh, d, 1)) / max(np.std(d), 1e-12)
            q = np.percentile(d, [0, 5, 50, 95, 100])
            print(f"  {path.stem:22s} {rounds:6d} " + " ".join(f"{x:6.3f}" for x in q) + f" {q[3] / q[1]:6.2f} {rough:6.2f}")


def fake_mosaic(mesh, n: int, seed: int = 0):
    """Random heptagons in the tangent planes at n blue-noise points (a stand-in for a packed layout)."""
    rng = np.random.default_rng(seed)
    points, face, bary = initial_points(mesh, n, rng=rng, iterations=5)
    normals = smooth_normals(mesh, face, bary)
    u, v = plane_frame(normals)
    angle = np.sort(rng.uniform(0, 2 * np.pi, (n, 7)), axis=1)
    radius = 0.4 * np.sqrt(mesh.area / n) * rng.uniform(0.8, 1.1, (n, 7))
    tiles = points[:, None] + (radius * np.cos(angle))[..., None] * u[:, None] + (radius * np.sin(angle))[..., None] * v[:, None]
    return list(tiles), normals


def bench_render(out: str | None = None) -> None:
    mesh = load_mesh(MESHES / "stanford_bunny.obj")
    tiles, normals = fake_mosaic(mesh, 2000)
    colours = tile_colours(np.arange(len(tiles)) % 5, rng=0)
    t, image = median_time(lambda: render(mesh, tiles, colours, normals=normals))
    t0, _ = median_time(lambda: render(mesh, [], np.zeros((0, 3))))
    print(f"render 1024x1024 (2x supersampled), bunny {len(mesh.faces)} faces + 2000 tiles "
          f"({len(tiles) * (5 + 14)} slab triangles): {t:.2f} s; base mesh alone {t0:.2f} s")
    if out:
        from surface.render import write_png
        write_png(out, image)


if __name__ == "__main__":
    if not MESHES.is_dir():
        sys.exit(f"{MESHES}: shared data not found (set MOSAICIST_SHARED_DATA)")
    chosen = sys.argv[1:] or ["closest", "sampling", "dts", "render"]
    for name in chosen:
        {"closest": bench_closest, "sampling": bench_sampling, "dts": bench_dts, "render": bench_render}[name]()
