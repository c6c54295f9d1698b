"""POV-Ray 3.7's pigment patterns, vectorised, and the weights of a pattern pigment's colours.

A pattern is a function ``f(points, params) -> values``: ``points`` an ``(n, 3)``
array in the pattern's own space, ``params`` the ``ddrlang.scene.Pattern``'s
parameters, the result ``(n,)`` float64 values (POV-Ray's ``Evaluate_TPat``
before frequency, phase and wave, ``source/backend/pattern/pattern.cpp``).
``@register("checker")`` enters a function in :data:`PATTERNS` under the
pattern's keyword; every module of this package registers its patterns when
imported, so a new pattern is a new function and no list to keep in step.

:func:`leaf_weights` (``renderer.patterns.blend``) turns a pattern pigment into
per-point weights of its leaf colours, the colour-map entries, list entries and
nested pigments' colours, so that a pixel stays linear in each of them.
"""
from __future__ import annotations

import importlib
import pkgutil

from renderer.patterns.registry import PATTERNS, register
from renderer.patterns.blend import drawn, leaf_weights

__all__ = ["PATTERNS", "drawn", "register", "leaf_weights"]

for _module in pkgutil.iter_modules(__path__):
    if _module.name not in ("registry", "blend"):
        importlib.import_module(f"{__name__}.{_module.name}")
