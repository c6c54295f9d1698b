"""``ddrc --images``: the pictures before and after, per-pixel clipping, and the plots.

OpenImageIO and matplotlib are imported only here, when pictures are asked for.
"""
from __future__ import annotations

from pathlib import Path

from ddrc.files import write_replacing


def write_images(directory: Path, result) -> None:
    """A CompileResult's pictures: before and after as linear EXR in the scene's
    working space; before, after and per-pixel-clipped as PNG soft proofs on its
    device; for a printer (or a device of several with one), the PNG ``proof``, the
    fitted picture as the printer prints it (``soft_proof``); the comparison and the
    error-against-time plot (``ddrc.files.IMAGE_FILES``), each replacing what is in
    ``directory`` whole."""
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
    printer = next((d for d in getattr(device, "members", (device,)) if d.kind == "printer"), None)
    if printer is not None:
        previews["proof"] = soft_proof(printer, images["after"].reshape(-1, 3),
                                       working_space).reshape(shape)
    for name, preview in previews.items():
        write_replacing(directory / f"{name}.png", lambda path, preview=preview: write_png(path, preview))
    write_replacing(directory / "comparison.png",
                    lambda path: plot_comparison(path, previews, result.report))
    write_replacing(directory / "error_vs_time.png", lambda path: plot_history(path, result.report))


def soft_proof(printer, rgb, working_space: str):
    """Linear sRGB of how ``printer`` prints scene colours ``rgb``: through its ICC
    profile by LittleCMS (Pillow's ImageCms: sRGB -> profile -> sRGB, relative
    colorimetric with black point compensation), or for a printer without a
    profile, each colour's nearest point of its gamut."""
    import numpy as np

    from renderer.images import linear_to_srgb

    if printer.profile_path is None:
        return printer.to_display_srgb(printer.project(printer.to_device(rgb, working_space)))
    from PIL import Image, ImageCms

    from solver.colorimetry import matrix_RGB_to_RGB

    srgb = rgb @ matrix_RGB_to_RGB(working_space, "srgb").T
    encoded = np.round(255 * linear_to_srgb(np.clip(srgb, 0.0, 1.0))).astype(np.uint8)
    screen = ImageCms.createProfile("sRGB")
    proof = ImageCms.buildProofTransform(
        screen, screen, ImageCms.getOpenProfile(printer.profile_path), "RGB", "RGB",
        renderingIntent=ImageCms.Intent.RELATIVE_COLORIMETRIC,
        proofRenderingIntent=ImageCms.Intent.RELATIVE_COLORIMETRIC,
        flags=ImageCms.Flags.SOFTPROOFING | ImageCms.Flags.BLACKPOINTCOMPENSATION)
    image = Image.frombytes("RGB", (len(encoded), 1), encoded.tobytes())
    shown = np.frombuffer(ImageCms.applyTransform(image, proof).tobytes(), np.uint8)
    return srgb_decode(shown.reshape(-1, 3) / 255.0)


def srgb_decode(encoded):
    """The inverse of the sRGB transfer function (IEC 61966-2-1), values in [0, 1]."""
    import numpy as np

    return np.where(encoded <= 0.04045, encoded / 12.92, ((encoded + 0.055) / 1.055) ** 2.4)


def plot_comparison(path: Path, previews: dict, report: dict) -> None:
    """The original picture, per-pixel clipping, the DDR result and its soft proof
    (for a printer) side by side."""
    import numpy as np

    from renderer.images import linear_to_srgb

    plt = pyplot()
    titles = {"before": "original (out of gamut)", "clipped": "per-pixel clipping",
              "after": f"ddrc ({report['status']})", "proof": "ddrc, soft proof of the print"}
    shown = [name for name in ("before", "clipped", "after", "proof") if name in previews]
    height, width = previews["before"].shape[:2]
    fig, axes = plt.subplots(1, len(shown), figsize=(len(shown) * width / 100, height / 100 + 0.4),
                             dpi=100)
    for ax, name in zip(axes, shown):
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
