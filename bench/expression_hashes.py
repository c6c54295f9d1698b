"""Hashes of many scenes' pixel expressions: the check that a change to the
renderer's speed leaves every picture and expression bit for bit as it was
(docs/scale.md).

    python -m bench.expression_hashes --write before.json   # on the code before
    python -m bench.expression_hashes --check before.json   # on the code after

The scenes: the examples, the showroom, the test scenes, the corpus scenes ddrc
draws (tests/data/corpus_drawn.json, every ``--stride``-th), a grid of 2,000
spheres, and the 10^5-triangle sphere mesh of the scaling bench.  Each is rendered
at 80x60 (the mesh and the grid at 160x120) and hashed over its symbols, monomials,
coefficients (values and sparsity) and transfer.  A scene that fails to load or
render is recorded with its error, so that a change of outcome is a difference too.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

from bench import corpus
from bench.common import ROOT, example_paths

SIZE = (80, 60)
LARGE_SIZE = (160, 120)
DRAWN = ROOT / "tests" / "data" / "corpus_drawn.json"


def expression_hash(expressions) -> str:
    """SHA-256 of everything a PixelExpressions holds."""
    digest = hashlib.sha256()
    coefficients = expressions.coefficients.tocsr()
    coefficients.sort_indices()
    for array in (coefficients.data, coefficients.indices, coefficients.indptr):
        digest.update(np.ascontiguousarray(array).tobytes())
    digest.update(repr((expressions.width, expressions.height, expressions.monomials,
                        [(s.name, s.variable) for s in expressions.symbols],
                        expressions.working_space, expressions.transfer)).encode())
    return digest.hexdigest()


def file_scenes(stride: int) -> list[Path]:
    """The scene files of the check."""
    scenes = list(example_paths()) + [ROOT / "bench" / "scenes" / "showroom.ddr"]
    scenes += sorted(p for p in (ROOT / "tests" / "scenes").rglob("*")
                     if p.suffix in (".pov", ".ddr"))
    root, _ = corpus.corpus_root()
    if root is not None and DRAWN.exists():
        drawn = sorted(json.loads(DRAWN.read_text())["scenes"])
        scenes += [root / name for name in drawn[::stride]]
    return scenes


def generated_scenes():
    """(name, scene, size) of the generated scenes: a sphere grid and a mesh."""
    import ddrlang

    from bench.bench_scaling import mesh_scene_objects, sphere_grid_scene, uv_sphere

    yield "grid of 2,000 spheres", ddrlang.parse(sphere_grid_scene(2000), "grid.pov"), LARGE_SIZE
    vertices, faces = uv_sphere(250, 200)
    yield "mesh of 99,500 triangles", mesh_scene_objects(vertices, faces), LARGE_SIZE


def hashes(stride: int, progress=print) -> dict[str, str]:
    """Every scene's hash, or its error, by name."""
    import ddrlang
    from renderer import render

    result = {}

    def one(name, make, size):
        try:
            scene = make()
            result[name] = expression_hash(render(scene, *size, workers=1))
        except Exception as err:  # noqa: BLE001 (a scene's outcome is what is compared)
            result[name] = f"error: {type(err).__name__}: {str(err).splitlines()[0][:200]}"
        progress(f"{name}: {result[name][:16]}")

    for path in file_scenes(stride):
        one(str(path.relative_to(ROOT) if path.is_relative_to(ROOT) else path),
            lambda: ddrlang.load(path, *SIZE), SIZE)
    for name, scene, size in generated_scenes():
        one(name, lambda: scene, size)
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", type=Path, help="write the hashes to this JSON file")
    group.add_argument("--check", type=Path, help="compare the hashes with this JSON file")
    parser.add_argument("--stride", type=int, default=3,
                        help="every STRIDE-th drawn corpus scene (default 3)")
    args = parser.parse_args(argv)
    found = hashes(args.stride)
    if args.write:
        args.write.write_text(json.dumps(found, indent=1, sort_keys=True) + "\n")
        print(f"{len(found)} scenes written to {args.write}")
        return 0
    before = json.loads(args.check.read_text())
    differ = sorted(name for name in found if before.get(name) != found[name])
    drawn = sum(not value.startswith("error") for value in found.values())
    print(f"{len(found)} scenes ({drawn} drawn), {len(differ)} differ")
    for name in differ:
        print(f"  {name}: {before.get(name, 'absent')[:40]} -> {found[name][:40]}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
