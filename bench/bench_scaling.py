"""Render time against object count: 10 to 100,000 spheres and a 10^6-triangle mesh.

Each scene is a square grid of spheres on a lit plane (shadows on, phong
highlights), seen from above at an angle so that every sphere is in the
picture, or one mesh (a UV sphere of many triangles) on the same plane.  ddrc's
parse (``ddrlang.parse``) and render (``renderer.render``, one thread per core)
are timed apart.  POV-Ray's trace time is given twice, both threads: its wall
time at the same size less its wall time at 1x1 (start-up, parse and bounding),
and its own "Trace Time" from its statistics (the 1x1 render of a large mesh
moves by more than the trace, so the difference can come out below zero).  The
10^6-triangle mesh is handed to the renderer as Python objects (a parsed
two-triangle mesh2 whose triangles are replaced), since reading 10^6 triangles
of text is the parser's work, not the renderer's; POV-Ray reads its text.

    python -m bench.bench_scaling            # 640x480, 10 .. 100,000 spheres, 10^6 triangles
    python -m bench.bench_scaling --quick    # 320x240, 10 .. 1,000 spheres, 10^4 triangles

A full run replaces the block of docs/scale.md that starts with
``<!-- begin generated: python -m bench.bench_scaling -->``.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from bench.common import ROOT, machine_info, machine_markdown, markdown_table

DOCS = ROOT / "docs" / "scale.md"
BEGIN = "<!-- begin generated: python -m bench.bench_scaling -->"
END = "<!-- end generated: scaling -->"
HEADER = """#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 14, -16>  look_at <0, 0, 1>  angle 60 }
light_source { <8, 30, -12> color rgb 1 }
plane { y, 0  pigment { color rgb 0.5 } }
"""


def sphere_grid_scene(count: int) -> str:
    """``count`` spheres in a square grid 20 units across, on the plane."""
    side = math.ceil(math.sqrt(count))
    spacing = 20.0 / side
    radius = 0.4 * spacing
    lines = [HEADER]
    for i in range(count):
        x = (i % side - (side - 1) / 2) * spacing
        z = (i // side - (side - 1) / 2) * spacing
        lines.append(f"sphere {{ <{x:.5f}, {radius:.5f}, {z:.5f}>, {radius:.5f}  pigment {{ "
                     f"color rgb <0.8, 0.3, 0.2> }}  finish {{ phong 0.5 }} }}")
    return "\n".join(lines) + "\n"


def uv_sphere(n_around: int, n_down: int):
    """Vertices (unit sphere) and faces of a UV sphere of ``2 n_around (n_down - 1)`` triangles."""
    theta = np.linspace(0.0, np.pi, n_down + 1)
    phi = np.linspace(0.0, 2 * np.pi, n_around + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    vertices = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_down), np.arange(n_around), indexing="ij")
    a = i * (n_around + 1) + j
    b, c, d = a + 1, a + n_around + 1, a + n_around + 2
    upper = np.stack([a, b, d], -1)[1:].reshape(-1, 3)
    lower = np.stack([a, d, c], -1)[:-1].reshape(-1, 3)
    return vertices, np.concatenate([upper, lower])


MESH_PLACE = "  pigment { color rgb <0.3, 0.6, 0.9> }  finish { phong 0.5 }  scale 6  translate <0, 6, 2>\n}\n"


def mesh_scene_text(vertices: np.ndarray, faces: np.ndarray) -> str:
    """The mesh as ``mesh2`` text, for POV-Ray."""
    def vectors(rows, fmt):
        return ",\n".join("<" + ",".join(fmt % v for v in row) + ">" for row in rows)
    return (HEADER + "mesh2 {\n  vertex_vectors { %d,\n%s }\n  face_indices { %d,\n%s }\n"
            % (len(vertices), vectors(vertices, "%.7g"), len(faces), vectors(faces, "%d"))
            + MESH_PLACE)


def mesh_scene_objects(vertices: np.ndarray, faces: np.ndarray):
    """The same scene for the renderer, its triangles put into a parsed small mesh."""
    import ddrlang

    small = mesh_scene_text(np.eye(3), np.array([[0, 1, 2]]))
    scene = ddrlang.parse(small, "mesh.pov")
    mesh = next(obj for obj in scene.objects if obj.shape.kind == "mesh")
    params = {"corners": vertices[faces], "normals": np.zeros((len(faces), 3, 3)),
              "smooth": np.zeros(len(faces), dtype=bool), "single": True}
    big = dataclasses.replace(mesh, shape=dataclasses.replace(mesh.shape, params=params))
    return dataclasses.replace(scene, objects=[big if obj is mesh else obj
                                               for obj in scene.objects])


def time_render(scene, width: int, height: int, repeats: int) -> tuple[float, float, float]:
    """Median wall times of ``renderer.render`` and of its set-up (the scene's
    check and the first tracer: shapes, materials, hierarchy, made as the render
    makes them), and the render's median CPU time (every thread's: what a busy
    machine changes least); the first run, which may load the compiled traversal
    from its cache, is not counted."""
    from renderer import render
    from renderer.drawable import check_drawable
    from renderer.render import first_tracer
    from renderer.scene_columns import ObjectColumns

    render(scene, 32, 24)
    times, setups, cpu = [], [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        render(scene, width, height)
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
        start = time.perf_counter()
        columns = ObjectColumns.of(scene.objects)
        check_drawable(scene, columns)
        first_tracer(scene, columns)
        setups.append(time.perf_counter() - start)
    return float(np.median(times)), float(np.median(setups)), float(np.median(cpu))


def povray_trace_seconds(text: str, width: int, height: int, repeats: int) -> tuple[float, float]:
    """POV-Ray's wall time at ``width x height`` less its wall time at 1x1, and its own
    trace time at ``width x height`` (its statistics' "Trace Time"): medians."""
    from renderer.povray import render_povray

    renders = [render_povray(text, width, height, statistics=True) for _ in range(repeats)]
    start_up = np.median([render_povray(text, 1, 1).seconds for _ in range(repeats)])
    return (float(np.median([r.seconds for r in renders]) - start_up),
            float(np.median([r.trace_seconds for r in renders])))


def run(quick: bool, progress=print, counts=None, mesh: bool = True) -> list[dict]:
    import ddrlang

    width, height = (320, 240) if quick else (640, 480)
    if counts is None:
        counts = [10, 100, 1000] if quick else [10, 100, 1000, 10_000, 100_000]
    rows = []
    for count in counts:
        text = sphere_grid_scene(count)
        start = time.perf_counter()
        scene = ddrlang.parse(text, "grid.pov")
        parse = time.perf_counter() - start
        render, setup, cpu = time_render(scene, width, height, 3)
        povray, povray_own = povray_trace_seconds(text, width, height, 3)
        rows.append({"scene": f"{count:,} spheres", "objects": count, "parse": parse,
                     "render": render, "setup": setup, "cpu": cpu, "povray": povray,
                     "povray_own": povray_own,
                     "width": width, "height": height, "load": os.getloadavg()[0]})
        progress(rows[-1])
    if not mesh:
        return rows
    around, down = (100, 51) if quick else (1000, 501)
    vertices, faces = uv_sphere(around, down)
    scene = mesh_scene_objects(vertices, faces)
    render, setup, cpu = time_render(scene, width, height, 3)
    povray, povray_own = povray_trace_seconds(mesh_scene_text(vertices, faces), width, height, 3)
    rows.append({"scene": f"mesh of {len(faces):,} triangles", "objects": len(faces),
                 "parse": None, "render": render, "setup": setup, "cpu": cpu, "povray": povray,
                 "povray_own": povray_own,
                 "width": width, "height": height, "load": os.getloadavg()[0]})
    progress(rows[-1])
    return rows


def ratio(render: float, povray: float) -> str:
    """ddrc's render time over POV-Ray's trace time, where that is above its noise."""
    return f"{render / povray:.1f}" if povray > 0.05 else "(POV-Ray's trace below its noise)"


def report_markdown(rows: list[dict], command: str, info: dict) -> str:
    table = markdown_table(
        ["scene", "ddrc parse (s)", "ddrc render (s)", "of which set-up (s)", "render CPU (s)",
         "POV-Ray trace, wall less 1x1 (s)", "ddrc / POV-Ray", "POV-Ray's Trace Time (s)",
         "ddrc / POV-Ray's Trace Time", "load"],
        [[r["scene"], "-" if r["parse"] is None else f"{r['parse']:.2f}", f"{r['render']:.2f}",
          f"{r['setup']:.2f}", f"{r['cpu']:.2f}", f"{r['povray']:.2f}",
          ratio(r["render"], r["povray"]), f"{r['povray_own']:.2f}",
          ratio(r["render"], r["povray_own"]), f"{r['load']:.1f}"]
         for r in rows])
    by_count = {r["objects"]: r for r in rows if "spheres" in r["scene"]}
    lines = [f"### Against object count at {rows[0]['width']}x{rows[0]['height']}", "",
             f"    {command}", "", table, ""]
    if 1000 in by_count and 100_000 in by_count:
        lines.append(f"Render time from 1,000 to 100,000 spheres grows "
                     f"{by_count[100_000]['render'] / by_count[1000]['render']:.2f}x "
                     f"(CPU time {by_count[100_000]['cpu'] / by_count[1000]['cpu']:.2f}x).")
        lines.append("")
    lines.append("Medians of 3 runs each; set-up is the scene's check and a tracer (shapes, "
                 "materials, hierarchy), the part that grows with the object count in Python; "
                 "render CPU is every thread's; load: the 1-minute load average after the row.")
    lines.append("")
    lines.append(machine_markdown(info))
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--no-docs", action="store_true", help="leave docs/scale.md alone")
    args = p.parse_args(argv)
    command = "python -m bench.bench_scaling" + (" --quick" if args.quick else "")
    rows = run(args.quick, progress=lambda r: print(r, flush=True))
    markdown = report_markdown(rows, command, machine_info())
    print(markdown)
    if not args.quick and not args.no_docs:
        from bench.run_all import replace_generated_block
        DOCS.write_text(replace_generated_block(DOCS.read_text(), markdown, BEGIN, END))
    return 0


if __name__ == "__main__":
    sys.exit(main())
