"""The baseline a user without pixel expressions would write: Gauss-Newton with a
finite-difference Jacobian from re-rendering the scene with ``povray``.

What it does, per iteration (a competent user's implementation, not a straw man):

- Unknowns: the declared, unlocked colours of the scene (V of them, 3
  components each), bounded as ddrc bounds them (``ColorSymbol.bounds``).
  Colours are written into the text with ``ddrlang.rewrite`` and rendered by
  the real POV-Ray, so every picture it judges is one the user would get.
- Jacobian: POV-Ray's colour channels never mix, so perturbing all three
  components of one colour in one render gives its three partial derivatives:
  V renders per Jacobian besides the current picture (V + 1 per iteration).
  The V renders run as frames of ONE povray process (``+KFI/+KFF`` with a
  ``#switch (frame_number)``), which saves POV-Ray's ~0.6 s start-up per
  render.  Forward differences with a step of 2% of the component (at least
  0.01), backward where the forward step would leave the bounds; the step is
  taken between the *written* values, and large beside povray's EXR
  precision (half float: 11-bit mantissa, ~5e-4 relative).
- Step: Gauss-Newton on the out-of-gamut pixels only (rows: device-space
  residual from the pixel to its projection pulled 1% towards the gamut's
  mid grey), with the bounds, solved by ``scipy.optimize.lsq_linear``.
- Backtracking: halve the step (up to 4 times) until the sum over all pixels
  of the squared device-space distance to the gamut decreases; one render
  per trial.
- Stop: converged when the max CIEDE2000 to the gamut of povray's picture is
  at most the tolerance (the same metric as ddrc, ``device.delta_e``);
  stalled when the line search fails or after ``max_iter`` iterations.
"""
from __future__ import annotations

import os
import re
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

MARGIN = 0.01  # aim this fraction of the way from the gamut boundary towards mid grey
RELATIVE_STEP = 0.02
MIN_STEP = 0.01
MAX_BACKTRACKS = 4


@dataclass
class FDRecord:
    iteration: int
    seconds: float  # since the start, all renders included
    max_de: float
    mean_de: float
    fraction_out: float
    renders: int  # povray frames so far


@dataclass
class FDResult:
    status: str  # "converged" | "stalled"
    message: str
    colors: dict  # name -> (3,) final value (as written)
    iterations: int
    renders: int
    povray_calls: int
    seconds: float
    history: list[FDRecord] = field(default_factory=list)


def render_frames(texts: list[str], width: int, height: int, timeout: float = 1800.0) -> list[np.ndarray]:
    """Render several scene texts as the frames of one POV-Ray process; linear pixels each.

    Same settings as ``renderer.povray.render_povray`` (pixel centres, no
    antialiasing, half-float EXR, empty user configuration).
    """
    from renderer.povray import PovrayError, povray_executable, read_exr

    exe = povray_executable()
    if exe is None:
        raise PovrayError("povray is not installed (Debian: apt-get install povray)")
    if len(texts) == 1:
        body = texts[0]
    else:
        cases = [f"#case ({k})\n{text}\n#break" for k, text in enumerate(texts, start=1)]
        body = "#switch (frame_number)\n" + "\n".join(cases) + "\n#end\n"
    with tempfile.TemporaryDirectory(prefix="ddrc-fd-") as tmp:
        tmp_path = Path(tmp)
        conf = tmp_path / ".povray" / "3.7"
        conf.mkdir(parents=True)
        (conf / "povray.conf").write_text("")
        (tmp_path / "scene.pov").write_text(body, encoding="utf-8")
        args = [exe, "+Iscene.pov", "+Oout.exr", "+FE", f"+W{width}", f"+H{height}",
                "-D", "-V", "-GA", "-A"]
        if len(texts) > 1:
            args += ["+KFI1", f"+KFF{len(texts)}"]
        proc = subprocess.run(args, cwd=tmp_path, env=dict(os.environ, HOME=str(tmp_path)),
                              capture_output=True, text=True, timeout=timeout)
        outputs = sorted(tmp_path.glob("out*.exr"),
                         key=lambda p: int(re.sub(r"\D", "", p.stem) or 0))
        if proc.returncode != 0 or len(outputs) != len(texts):
            raise PovrayError(f"povray failed (exit {proc.returncode}, {len(outputs)} of "
                              f"{len(texts)} frames):\n{(proc.stdout + proc.stderr)[-2000:]}")
        return [read_exr(p) for p in outputs]


def fit_finite_difference(text: str, filename: str, device, width: int, height: int, *,
                          tolerance: float = 0.5, max_iter: int = 10, batch: bool = True) -> FDResult:
    """Fit the scene's declared colours to ``device`` by Gauss-Newton over povray renders.

    ``batch=False`` renders every frame in its own povray process, as a user
    who calls povray once per picture would.
    """
    import ddrlang
    from ddrlang.rewrite import quantizer
    from scipy.optimize import lsq_linear

    start = time.perf_counter()
    scene = ddrlang.parse(text, filename=filename, width=width, height=height)
    ws = scene.working_space
    Md, b = device.affine(ws)
    names = [name for name, s in scene.colors.items() if s.is_variable]
    symbols = [scene.colors[name] for name in names]
    lower = np.array([s.bounds()[0] for s in symbols]).reshape(-1, 3)
    upper = np.array([s.bounds()[1] for s in symbols]).reshape(-1, 3)
    centre = device.project(device.to_device(np.full((1, 3), 0.5), ws))[0]
    counts = {"renders": 0, "calls": 0}

    written = quantizer(symbols)

    def scene_text(values):
        return ddrlang.rewrite(text, scene, dict(zip(names, values)))

    def pictures(value_sets):
        """Working-space pixels (N, 3) of the scene at each set of colour values."""
        texts = [scene_text(v) for v in value_sets]
        groups = [texts] if batch else [[t] for t in texts]
        images = [im for group in groups for im in render_frames(group, width, height)]
        counts["renders"] += len(texts)
        counts["calls"] += len(groups)
        return [im.reshape(-1, 3) for im in images]

    def merit(x):
        d = x - device.project(x)
        return float(np.sum(d * d))

    values = written(np.array([s.value for s in symbols]).reshape(-1, 3))
    P = pictures([values])[0]
    x = device.to_device(P, ws)
    de = device.delta_e(x)
    history: list[FDRecord] = []

    def record(iteration):
        history.append(FDRecord(iteration, time.perf_counter() - start, float(de.max(initial=0.0)),
                                float(de.mean()), float(np.mean(de > tolerance)), counts["renders"]))

    record(0)
    iteration = 0
    while True:
        if de.max(initial=0.0) <= tolerance:
            status, message = "converged", "every pixel within tolerance"
            break
        if iteration >= max_iter:
            status, message = "stalled", f"iteration limit ({max_iter}) reached"
            break
        if not names:
            status, message = "stalled", "no declared, unlocked colour to change"
            break
        iteration += 1
        out = ~device.contains(x)
        target = centre + (1.0 - MARGIN) * (device.project(x[out]) - centre)
        residual = (target - x[out]).ravel()

        # Forward (backward at an upper bound) differences, one frame per colour.
        steps = np.maximum(RELATIVE_STEP * np.abs(values), MIN_STEP)
        probes = []
        for i in range(len(names)):
            probe = values.copy()
            probe[i] = np.where(values[i] + steps[i] > upper[i], values[i] - steps[i],
                                values[i] + steps[i])
            probes.append(written(np.clip(probe, lower, upper)))
        # Rows (pixel, device component d), columns (colour i, channel c):
        # dx[d] / dv[i, c] = Md[d, c] * dP[c] / dv[i, c], channels never mix.
        jacobian = np.zeros((int(out.sum()), 3, len(names), 3))
        for i, Pi in enumerate(pictures(probes)):
            h = probes[i][i] - values[i]
            dP = np.divide(Pi[out] - P[out], h, out=np.zeros((int(out.sum()), 3)), where=h != 0)
            jacobian[:, :, i, :] = Md[None, :, :] * dP[:, None, :]
        J = jacobian.reshape(-1, len(names) * 3)
        step = lsq_linear(J, residual, bounds=((lower - values).ravel(), (upper - values).ravel()),
                          method="trf", lsmr_tol="auto").x.reshape(-1, 3)

        current, alpha, accepted = merit(x), 1.0, False
        for _ in range(MAX_BACKTRACKS + 1):
            trial = written(np.clip(values + alpha * step, lower, upper))
            P_trial = pictures([trial])[0]
            x_trial = device.to_device(P_trial, ws)
            if merit(x_trial) < current:
                values, P, x, accepted = trial, P_trial, x_trial, True
                break
            alpha *= 0.5
        if not accepted:
            status, message = "stalled", "the line search found no decrease of the gamut error"
            break
        de = device.delta_e(x)
        record(iteration)
    return FDResult(status=status, message=message, colors=dict(zip(names, values)),
                    iterations=iteration, renders=counts["renders"], povray_calls=counts["calls"],
                    seconds=time.perf_counter() - start, history=history)


def frame_costs(text: str, width: int, height: int, frames: int = 6, repeats: int = 3) -> dict:
    """Wall time of one povray render in its own process, and per frame when ``frames``
    renders share one process (how the baseline renders its Jacobian): medians."""
    from bench.common import timed

    single = timed(lambda: render_frames([text], width, height), repeats).median
    batch = timed(lambda: render_frames([text] * frames, width, height), repeats).median
    return {"width": width, "height": height, "frames": frames, "repeats": repeats,
            "single_seconds": single, "batch_seconds": batch, "per_frame_seconds": batch / frames}
