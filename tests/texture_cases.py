"""What the texture tests (test_normals, test_patterns) ask of one block of a
texture on a unit sphere: which parts ddrc names as not drawn, and the error of a
bad one."""
from __future__ import annotations

import pytest

import ddrlang
from ddrlang.errors import DdrError
from renderer.drawable import undrawn


def on_a_sphere(header: str, block: str, body: str) -> str:
    """``header``, then a unit sphere with ``block { body }`` (a pigment, a normal)."""
    return header + f"sphere {{ 0, 1 {block} {{ {body} }} }}"


def undrawn_names(text: str) -> list[str]:
    """The names of the parts of ``text``'s scene that ddrc does not draw yet."""
    return [feature.name for feature in undrawn(ddrlang.parse(text))]


def parse_error(*parse_args) -> DdrError:
    """The DdrError that ``ddrlang.parse(*parse_args)`` must raise."""
    with pytest.raises(DdrError) as caught:
        ddrlang.parse(*parse_args)
    return caught.value
