"""The registry of pattern functions by keyword."""
from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

#: ``f(points (n, 3), params) -> (n,) values``
PatternFunction = Callable[[np.ndarray, Mapping], np.ndarray]

#: keyword -> pattern function (``ddrlang.scene.Pattern.kind``)
PATTERNS: dict[str, PatternFunction] = {}


def register(name: str):
    """Enter the decorated function in :data:`PATTERNS` as the pattern ``name``."""
    def enter(function: PatternFunction) -> PatternFunction:
        PATTERNS[name] = function
        return function
    return enter
