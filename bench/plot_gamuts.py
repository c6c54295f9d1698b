"""Draw the gamuts of srgb, rec2020 and printer together: docs/gamuts.png.

Left: CIE 1931 xy chromaticities of the colours each device can show, as a
scene sees them (every device's white is the scene white, so the printer's
media-relative XYZ is Bradford-adapted from D50 to the sRGB white, as
``to_display_srgb`` does). Centre and right: constant-lightness slices in
CIELAB relative to each device's white (``device.to_lab``), found by
bisection on chroma with ``device.contains`` for every hue.

    python bench/plot_gamuts.py [--output docs/gamuts.png]
"""
import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from solver import colorimetry, devices  # noqa: E402

STYLE = {"srgb": ("tab:blue", "-"), "rec2020": ("tab:green", "--"), "printer": ("tab:red", "-")}


def device_from_lab(device, Lab):
    """Inverse of ``device.to_lab``: CIELAB (device white) -> device space."""
    if device.kind == "printer":
        return colorimetry.Lab_to_XYZ(Lab, device.white)
    XYZ = colorimetry.Lab_to_XYZ(Lab, colorimetry.white_XYZ(device.name))
    return XYZ @ np.linalg.inv(colorimetry.matrix_RGB_to_XYZ(device.name)).T


def slice_boundary(device, lightness, hues=720, steps=50, max_chroma=250.0):
    """(a*, b*) of the gamut boundary at ``lightness`` for each hue angle."""
    angle = np.linspace(0.0, 2 * np.pi, hues)
    low, high = np.zeros(hues), np.full(hues, max_chroma)
    for _ in range(steps):
        chroma = (low + high) / 2
        Lab = np.column_stack([np.full(hues, lightness),
                               chroma * np.cos(angle), chroma * np.sin(angle)])
        inside = device.contains(device_from_lab(device, Lab))
        low, high = np.where(inside, chroma, low), np.where(inside, high, chroma)
    return low * np.cos(angle), low * np.sin(angle)


def chromaticity_outline(device):
    """xy polygon of the device's colours, seen through its map to sRGB."""
    from scipy.spatial import ConvexHull
    if device.kind == "printer":
        corners = device.polytope.vertices
    else:
        corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)[1:]
    XYZ = device.to_display_srgb(corners) @ colorimetry.matrix_RGB_to_XYZ("srgb").T
    xy = XYZ[:, :2] / XYZ.sum(axis=1, keepdims=True)
    outline = xy[ConvexHull(xy).vertices]
    return np.vstack([outline, outline[:1]])


def spectral_locus():
    import colour
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"].copy().trim(
        colour.SpectralShape(380, 700, 1))
    xy = colour.XYZ_to_xy(cmfs.values)
    return np.vstack([xy, xy[:1]])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", default=str(ROOT / "docs" / "gamuts.png"))
    args = parser.parse_args(argv)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = ["rec2020", "srgb", "printer"]
    figure, axes = plt.subplots(1, 3, figsize=(15, 5.2))
    locus = spectral_locus()
    axes[0].plot(locus[:, 0], locus[:, 1], color="0.4", lw=1, label="spectral locus")
    for name in names:
        device = devices.get(name)
        colour_, dash = STYLE[name]
        xy = chromaticity_outline(device)
        axes[0].plot(xy[:, 0], xy[:, 1], color=colour_, ls=dash, lw=2, label=name)
        for ax, lightness in zip(axes[1:], (50, 80)):
            a, b = slice_boundary(device, lightness)
            ax.plot(a, b, color=colour_, ls=dash, lw=2, label=name)
    printer = devices.get("printer")
    axes[0].scatter(*chromaticity_of_patches(printer).T, s=6, color="tab:red", alpha=0.5,
                    label="FOGRA39 patches")
    axes[0].set(xlabel="x", ylabel="y", xlim=(0, 0.8), ylim=(0, 0.9),
                title="CIE 1931 xy (all devices' whites = scene white)")
    for ax, lightness in zip(axes[1:], (50, 80)):
        ax.set(xlabel="a*", ylabel="b*", xlim=(-150, 150), ylim=(-150, 150),
               title=f"CIELAB slice at L* = {lightness} (relative to device white)")
        ax.axhline(0, color="0.8", lw=0.5)
        ax.axvline(0, color="0.8", lw=0.5)
    for ax in axes:
        ax.set_aspect("equal")
        ax.legend(loc="upper right", fontsize=8)
    figure.suptitle("ddrc device gamuts: sRGB, ITU-R BT.2020 and FOGRA39 coated offset print")
    figure.tight_layout()
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")


def chromaticity_of_patches(printer):
    XYZ = printer.to_display_srgb(printer.patches_XYZ) @ colorimetry.matrix_RGB_to_XYZ("srgb").T
    return XYZ[:, :2] / XYZ.sum(axis=1, keepdims=True)


if __name__ == "__main__":
    main()
