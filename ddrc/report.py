"""The run's report: the JSON dict ``ddrc --report`` writes and the summary it prints."""
from __future__ import annotations


def color_change(device, working_space: str, before, after, transfer) -> float:
    """CIEDE2000 between two colours seen as pixels on ``device``, through the scene's
    gamma ``transfer`` (renderer.expressions.Transfer) as POV-Ray writes them."""
    import numpy as np

    from solver.colorimetry import delta_E_2000

    light = transfer.apply(np.array([before, after], dtype=float))
    lab = device.to_lab(device.to_device(light, working_space))
    return float(delta_E_2000(lab[0], lab[1]))


def report_dict(scene, expressions, device, options, result, filename: str,
                picture_change: bool = True) -> dict:
    """The JSON report: everything but timings is deterministic.  ``picture_change``:
    whether the history gives each iteration's picture change."""
    reaching = {symbol.name for symbol in expressions.symbols}
    colors = {}
    for name, symbol in sorted(scene.colors.items()):
        if name not in result.colors:
            continue
        before = [float(c) for c in symbol.value]
        after = [float(c) for c in result.colors[name]]
        colors[name] = {"before": before, "after": after,
                        "delta_e": round(color_change(device, scene.working_space, before, after,
                                                       expressions.transfer), 4)}
    history = [{"iteration": r.iteration, "seconds": r.seconds, "max_de": r.max_de,
                "mean_de": r.mean_de, "fraction_out": r.fraction_out, "step": r.step}
               | ({"picture_change_mean": r.picture_change_mean,
                   "picture_change_p95": r.picture_change_p95} if picture_change else {})
               | ({"per_device": {name: {"max_de": s.max_de, "mean_de": s.mean_de,
                                         "fraction_out": s.fraction_out}
                                  for name, s in r.per_device.items()}} if r.per_device else {})
               for r in result.history]
    return {
        "input": filename, "device": device.name,
        "devices": [member.name for member in getattr(device, "members", (device,))], "working_space": scene.working_space,
        "gamma": scene.settings.gamma.reason,
        "width": options.width, "height": options.height, "aa": options.aa,
        "method": options.method, "target": options.target, "tolerance": options.tolerance,
        "allowance": options.allowance, "least_change": options.least_change,
        "status": str(result.status), "message": result.message, "iterations": result.iterations,
        "seconds": result.seconds, "history": history, "colors": colors,
        # the colours of the scene's own file: an include declares many it does not use
        "unused": sorted(name for name, s in scene.colors.items()
                         if name not in reaching and s.included_by is None),
        "included": {name: scene.colors[name].literal.filename for name in sorted(result.colors)
                     if name in scene.colors and scene.colors[name].included_by is not None},
        "locked": sorted(name for name, s in scene.colors.items() if s.locked),
    }


def summary_text(report: dict, top: int = 5) -> str:
    """The short table printed at the end of a run."""
    last = report["history"][-1] if report["history"] else None
    lines = [f"status      {report['status']}",
             f"iterations  {report['iterations']}",
             f"seconds     {report['seconds']:.2f}"]
    if last is not None:
        lines.append(f"gamut error max ΔE00 {last['max_de']:.3f}, mean {last['mean_de']:.3f}, "
                     f"{100 * last['fraction_out']:.2f}% of pixels out (tolerance {report['tolerance']})")
        for name, error in last.get("per_device", {}).items():
            lines.append(f"  on {name:<10} max ΔE00 {error['max_de']:.3f}, mean "
                         f"{error['mean_de']:.3f}, {100 * error['fraction_out']:.2f}% of pixels out")
    changed = sorted(report["colors"].items(), key=lambda item: -item[1]["delta_e"])
    changed = [(n, c) for n, c in changed if c["delta_e"] > 0][:top]
    if changed:
        lines.append("colours that changed most (ΔE00):")
        for name, c in changed:
            before = ", ".join(f"{v:.4g}" for v in c["before"])
            after = ", ".join(f"{v:.4g}" for v in c["after"])
            lines.append(f"  {name:<16} {c['delta_e']:7.2f}   <{before}> -> <{after}>")
    if report["message"]:
        lines.append(report["message"])
    return "\n".join(lines)
