"""``ddrc --images``: the pictures before and after, per-pixel clipping, and the plots.

OpenImageIO and matplotlib are imported only here, when pictures are asked for.
"""
from __future__ import annotations

from pathlib import Path

from ddrc.files import write_replacing


def write_images(directory: Path, result) -> None:
    """A CompileResult's pictures: before and after as linear EXR in the scene's
    working space; before, after and per-pixel-clipped as PNG soft proofs on its
    device; the comparison and the error-against-time plot (``ddrc.files.IMAGE_FILES``),
    each replacing what is in ``directory`` whole."""
    from renderer.images import colorspace_for, write_exr, write_png

    device, expressions = result.device, result.expressions
    working_space = expressions.working_space
    directory.mkdir(parents=True, exist_ok=True)
    images = {"before": expressions.evaluate(), "after": expressions.evaluate(result.fit.values)}
    shape = images["before"].shape
    before_device = device.to_device(images["before"].reshape(-1, 3), working_space)
    pictures = {
        "before": before_device,
        "after": device.to_device(images["after"].reshape(-1, 3), working_space),
        "clipped": device.project(before_device),
    }
    colorspace = colorspace_for(working_space)
    for name, image in images.items():
        write_replacing(directory / f"{name}.exr",
                        lambda path, image=image: write_exr(path, image, colorspace=colorspace))
    previews = {name: device.to_display_srgb(pixels).reshape(shape) for name, pixels in pictures.items()}
    for name, preview in previews.items():
        write_replacing(directory / f"{name}.png", lambda path, preview=preview: write_png(path, preview))
    write_replacing(directory / "comparison.png",
                    lambda path: plot_comparison(path, previews, result.report))
    write_replacing(directory / "error_vs_time.png", lambda path: plot_history(path, result.report))


def plot_comparison(path: Path, previews: dict, report: dict) -> None:
    """The original picture, per-pixel clipping and the DDR result side by side."""
    import numpy as np

    from renderer.images import linear_to_srgb

    plt = pyplot()
    titles = {"before": "original (out of gamut)", "clipped": "per-pixel clipping",
              "after": f"ddrc ({report['status']})"}
    height, width = previews["before"].shape[:2]
    fig, axes = plt.subplots(1, 3, figsize=(3 * width / 100, height / 100 + 0.4), dpi=100)
    for ax, name in zip(axes, ("before", "clipped", "after")):
        ax.imshow(linear_to_srgb(np.clip(previews[name], 0.0, 1.0)))
        ax.set_title(titles[name], fontsize=9)
        ax.axis("off")
    fig.suptitle(f"{Path(report['input']).name} on {report['device']}", fontsize=10)
    save_figure(fig, path)


def pyplot():
    """matplotlib's pyplot on the file-only Agg backend, loaded only when a plot is made."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path) -> Path:
    """Lay out, write and close a matplotlib figure."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_history(path: Path, report: dict) -> None:
    """Gamut error (max and mean ΔE00) against the solver's time, on a log scale."""
    plt = pyplot()

    seconds = [h["seconds"] for h in report["history"]]
    fig, ax = plt.subplots(figsize=(5, 3.2), dpi=100)
    ax.semilogy(seconds, [max(h["max_de"], 1e-3) for h in report["history"]], "o-", label="max ΔE00")
    ax.semilogy(seconds, [max(h["mean_de"], 1e-3) for h in report["history"]], "s--", label="mean ΔE00")
    ax.axhline(report["tolerance"], color="grey", lw=0.8, ls=":", label="tolerance")
    ax.set_xlabel("solver time (s)")
    ax.set_ylabel("gamut error (CIEDE2000)")
    ax.set_title(f"{Path(report['input']).name} on {report['device']} ({report['method']})")
    ax.legend()
    save_figure(fig, path)
