"""Golden files: for every example and device, the rewritten scene and its summary.

Regenerate them all (after a deliberate change, then review the diff) with

    python tests/golden.py
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import ddrc  # noqa: E402

EXAMPLES = ROOT / "examples"
GOLDEN = EXAMPLES / "golden"
DEVICES = ("srgb", "printer")


def example_scenes() -> list[Path]:
    return sorted(EXAMPLES.glob("*.pov"))


def golden_paths(scene: Path, device: str) -> tuple[Path, Path]:
    stem = f"{scene.stem}.{device}"
    return GOLDEN / f"{stem}.pov", GOLDEN / f"{stem}.summary.json"


def summary(report: dict) -> dict:
    """The deterministic part of a report, rounded coarsely enough that last-bit
    differences between machines do not change it."""
    last = report["history"][-1]
    return {
        "device": report["device"],
        "status": report["status"],
        "iterations": report["iterations"],
        "max_de": round(last["max_de"], 2),
        "fraction_out": round(last["fraction_out"], 4),
        "picture_change_mean": round(last["picture_change_mean"], 2),
        "colors": {name: {"before": c["before"], "after": [float(f"{v:.5g}") for v in c["after"]],
                          "delta_e": round(c["delta_e"], 2)}
                   for name, c in report["colors"].items()},
        "unused": report["unused"],
        "locked": report["locked"],
    }


def summary_json(report: dict) -> str:
    return json.dumps(summary(report), indent=2, sort_keys=True) + "\n"


def compile_example(scene: Path, device: str):
    return ddrc.compile(scene.read_text(encoding="utf-8"), filename=scene.name, device=device)


def update() -> None:
    GOLDEN.mkdir(exist_ok=True)
    for scene in example_scenes():
        for device in DEVICES:
            outcome = compile_example(scene, device)
            text_path, summary_path = golden_paths(scene, device)
            text_path.write_text(outcome.text, encoding="utf-8", newline="")
            summary_path.write_text(summary_json(outcome.report), encoding="utf-8")
            print(f"{text_path.relative_to(ROOT)}: {outcome.status}, "
                  f"{outcome.report['iterations']} iterations")


if __name__ == "__main__":
    update()
