"""POV-Ray 3.7's pigment patterns, vectorised, and the weights of a pattern pigment's colours.

A pattern is a function ``f(points, params) -> values``: ``points`` an ``(n, 3)``
array in the pattern's own space, ``params`` the ``ddrlang.scene.Pattern``'s
parameters, the result ``(n,)`` float64 values (POV-Ray's ``Evaluate_TPat``
before frequency, phase and wave, ``source/backend/pattern/pattern.cpp``).
:data:`PATTERNS` holds them by keyword: ``@register("checker")`` enters one
(``geometric.py``), and the noise patterns of ``noisy.py`` (docs/patterns.md)
are entered from its ``NOISY_PATTERNS``.

:func:`leaf_weights` (``renderer.patterns.blend``) turns a pattern pigment into
per-point weights of its leaf colours, the colour-map entries, list entries and
nested pigments' colours, so that a pixel stays linear in each of them.
"""
from __future__ import annotations

from renderer.patterns import function, geometric, tilings  # noqa: F401  (register their patterns)
from renderer.patterns.blend import drawn, leaf_weights
from renderer.patterns.noisy import NOISY_PATTERNS
from renderer.patterns.registry import PATTERNS, register

for _name, _function in NOISY_PATTERNS.items():
    PATTERNS.setdefault(_name, _function)

__all__ = ["PATTERNS", "drawn", "register", "leaf_weights"]
