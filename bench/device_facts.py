"""Print the measured facts of ddrc's devices quoted in docs/devices.md.

    python bench/device_facts.py
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from solver import devices  # noqa: E402


def srgb_cube_grid(n):
    g = np.linspace(0.0, 1.0, n)
    return np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)


def surface_depth(printer):
    """(ΔE00 depth inside the hull, CMYK) of the patches on the gamut's light surface
    (no black, at least one of C, M, Y at 0): 0 where the hull is faithful; a
    concave gamut leaves them inside.  The depth is each facet's distance in
    CIEDE2000's local quadratic form (``solver.metric``), the nearest facet's."""
    from solver.metric import device_metric
    hull, cmyk = printer.polytope, printer.patches_cmyk
    surface = (cmyk[:, 3] == 0) & (cmyk[:, :3].min(axis=1) == 0)
    x = printer.patches_XYZ[surface]
    inverse = np.linalg.inv(device_metric(printer, x))
    reach = np.sqrt(np.einsum("fi,nij,fj->nf", hull.normals, inverse, hull.normals))
    depth = ((hull.offsets - x @ hull.normals.T) / reach).min(axis=1)
    return depth, cmyk[surface]


def main():
    printer = devices.get("printer")
    no_bpc = devices.get("printer", bpc=False)
    srgb = devices.get("srgb")
    hull = printer.polytope
    print(f"printer hull: {len(hull.vertices)} vertices, {len(hull.edges)} edges, "
          f"{len(hull.normals)} planar facets (from {hull.triangles} Qhull triangles), "
          f"{len(printer.patches_XYZ)} patches")
    t = printer.black_point
    print(f"black point: t_bk = {t:.6f}, L* = {printer.to_lab(t * printer.white)[0]:.3f}")
    lab = printer.to_lab(printer.patches_XYZ)
    print(f"darkest patch: L* = {lab[:, 0].min():.3f} (media-relative)")

    rng = np.random.default_rng(0).random((1_000_000, 3))
    for name, device in (("with BPC", printer), ("without BPC", no_bpc)):
        grid = device.contains(device.to_device(srgb_cube_grid(65))).mean()
        random = device.contains(device.to_device(rng)).mean()
        print(f"sRGB cube inside the printer {name}: {grid:.4f} of a 65^3 grid, "
              f"{random:.4f} of 1e6 uniform random colours")

    outside = ~srgb.contains(printer.to_display_srgb(printer.patches_XYZ))
    inks = printer.patches_cmyk[outside]
    print(f"patches outside sRGB: {outside.sum()}, of which {(inks[:, [0, 2]].max(axis=1) > 0).sum()} "
          f"have cyan or yellow ink")
    print(f"patches inside the hull: all {bool(printer.contains(printer.patches_XYZ).all())} "
          f"(max slack {hull.slack(printer.patches_XYZ).max():.1e})")
    depth, surface = surface_depth(printer)
    worst = np.argmax(depth)
    print(f"light-surface patches (K 0, one of C, M, Y 0): {len(depth)}; ΔE00 inside the hull: "
          f"median {np.median(depth):.2f}, max {depth.max():.2f} at CMYK "
          f"{' '.join(f'{v:g}' for v in surface[worst])}; {(depth > 0.5).sum()} deeper than 0.5")
    cyan = printer.patches_XYZ[(printer.patches_cmyk == [100, 0, 0, 0]).all(axis=1)][0]
    print(f"100% cyan in linear sRGB: {np.round(printer.to_display_srgb(cyan), 4)}")
    for name, device in (("with BPC", printer), ("without BPC", no_bpc)):
        blue = device.to_device([0.0, 0.0, 1.0])
        black = device.to_device([0.0, 0.0, 0.0])
        print(f"{name}: sRGB blue primary inside: {bool(device.contains(blue))}, "
              f"dE00 to gamut {device.delta_e(blue):.2f}; scene black inside: "
              f"{bool(device.contains(black))}, dE00 to gamut {device.delta_e(black):.2f}, "
              f"nearest Lab {np.round(device.to_lab(device.project(black)), 2)}")
    for name in ("p3", "adobergb", "rec2020", "crt"):
        device = devices.get(name)
        inside = device.contains(device.to_device(srgb_cube_grid(65))).mean()
        print(f"sRGB cube inside {name}: {inside:.4f}")


if __name__ == "__main__":
    main()
