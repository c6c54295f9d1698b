"""POV-Ray's arrays: ``array[N]``, ``array[N][M] { {...}, {...} }``, ``A[i][j]``.

An :class:`ArrayValue` holds its sizes and its elements in one flat list, row
by row (the last index varies fastest).  POV-Ray's rules, which the evaluator
(:mod:`ddrlang.evaluate_expressions`) applies where it reads the indices:

* a size or an index is truncated toward zero (``A[1.9]`` is ``A[1]``); a size
  under 1 after truncation is refused; an index is checked before truncation,
  so ``A[-0.5]`` is a negative index, as POV-Ray says;
* an element that was never given a value cannot be read (``defined`` tells);
* all the elements of one array are of one type, the first one given's
  (POV-Ray: "Attempted to redefine float identifier as vector identifier");
* ``#declare B = A`` copies the array; a macro's parameter is the caller's own.
"""
from __future__ import annotations

import math

from ddrlang import expressions as ex

#: The most elements an array may have in all: POV-Ray's limit is its memory.
ARRAY_ELEMENT_LIMIT = 10_000_000


class _Unset:
    def __repr__(self):
        return "UNSET"


#: An element no value was given yet.
UNSET = _Unset()


class ArrayValue:
    """An array: ``sizes`` (one per dimension) and ``elements``, flat, row by row."""

    type_name = "an array"
    __slots__ = ("sizes", "elements", "element_type")

    def __init__(self, sizes: tuple[int, ...], elements: list | None = None):
        self.sizes = sizes
        self.elements = elements if elements is not None else [UNSET] * math.prod(sizes)
        self.element_type = None  # the type_name of the elements, once one is given

    def copy(self) -> ArrayValue:
        """A copy as ``#declare B = A`` makes: its array elements copied too."""
        fresh = ArrayValue(self.sizes, [element.copy() if isinstance(element, ArrayValue)
                                        else element for element in self.elements])
        fresh.element_type = self.element_type
        return fresh

    def offset(self, indices: list[int]) -> int:
        """The place in ``elements`` of the element at ``indices`` (checked by the caller)."""
        offset = 0
        for size, index in zip(self.sizes, indices):
            offset = offset * size + index
        return offset

    def set(self, offset: int, value) -> None:
        """Give the element at ``offset`` a value (ExpressionError if not of the
        elements' type)."""
        kind = element_type(value)
        if self.element_type is None:
            self.element_type = kind
        elif kind != self.element_type:
            raise ex.ExpressionError(f"an array's elements are all of one type: this one "
                                     f"holds {self.element_type}, not {kind}")
        self.elements[offset] = value


def element_type(value) -> str:
    """The type an element counts as: all objects are one type, as in POV-Ray."""
    return ex.type_name(value)


def checked_size(size: float) -> int:
    """A dimension's size as POV-Ray takes it: truncated, at least 1 (ExpressionError)."""
    if not size >= 1.0:  # also NaN
        raise ex.ExpressionError(f"an array's size must be at least 1, not "
                                 f"{size:g}", "value")
    if size > ARRAY_ELEMENT_LIMIT:
        raise ex.ExpressionError(f"an array of {size:g} elements is too large: at most "
                                 f"{ARRAY_ELEMENT_LIMIT:,}", "value")
    return int(size)


def checked_index(index: float, size: int, dimension: int, dimensions: int) -> int:
    """An index as POV-Ray takes it: not negative, truncated, below ``size`` (ExpressionError)."""
    if index < 0.0:
        raise ex.ExpressionError(f"the index {index:g} is negative: an array's indices "
                                 "start at 0", "value")
    if not index < size:  # also NaN
        which = f" of dimension {dimension + 1}" if dimensions > 1 else ""
        raise ex.ExpressionError(f"the index {index:g} is out of range: the array's size"
                                 f"{which} is {size} (indices 0 to {size - 1})", "value")
    return int(index)
