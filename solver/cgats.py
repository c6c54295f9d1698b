"""A small reader of CGATS text (ANSI CGATS.17, and Argyll's .ti1/.ti3 flavour).

A CGATS file is a first line naming the file type (``CGATS.17``, ``CTI3``,
``IT8.7/4``...), then keyword lines ``NAME value`` (``KEYWORD "NAME"`` declares
a non-standard keyword), a field list between ``BEGIN_DATA_FORMAT`` and
``END_DATA_FORMAT``, and rows of values between ``BEGIN_DATA`` and ``END_DATA``.
A file may hold several such tables, each with its own header; ``#`` starts a
comment.  The reader keeps every value as text; ``CgatsTable.column`` turns a
field into numbers.
"""
from __future__ import annotations

import shlex
from dataclasses import dataclass, field

import numpy as np


class CgatsError(ValueError):
    """Text that is not CGATS as this reader understands it (the message says where)."""


@dataclass
class CgatsTable:
    """One table of a CGATS file.

    Attributes
    ----------
    file_type : str
        The first line of the file (``"CTI3"``, ``"CGATS.17"``...).
    keywords : dict
        ``NAME -> value`` of the header's keyword lines (quotes removed).
    fields : tuple of str
        The ``DATA_FORMAT`` field names, in order.
    rows : list of tuple of str
        The ``DATA`` rows, one value per field.
    """

    file_type: str
    keywords: dict[str, str] = field(default_factory=dict)
    fields: tuple[str, ...] = ()
    rows: list[tuple[str, ...]] = field(default_factory=list)

    def column(self, name: str) -> np.ndarray:
        """The field ``name`` as float64 numbers (CgatsError if absent or not numeric)."""
        if name not in self.fields:
            raise CgatsError(f"no field {name!r}; fields: {', '.join(self.fields)}")
        index = self.fields.index(name)
        try:
            return np.array([float(row[index]) for row in self.rows])
        except ValueError as error:
            raise CgatsError(f"field {name!r} is not numeric: {error}") from None

    def columns(self, names) -> np.ndarray:
        """(rows, len(names)) float64: several fields side by side."""
        return np.column_stack([self.column(name) for name in names])


def read_cgats(text: str) -> list[CgatsTable]:
    """The tables of the CGATS ``text``, in file order.

    Raises
    ------
    CgatsError
        For an empty file, a data row with the wrong number of values, a
        ``NUMBER_OF_SETS`` that disagrees with the rows, or an unclosed section.

    Examples
    --------
    >>> table, = read_cgats('CGATS.17\\nNUMBER_OF_FIELDS 2\\nBEGIN_DATA_FORMAT\\n'
    ...                     'SAMPLE_ID LAB_L\\nEND_DATA_FORMAT\\nNUMBER_OF_SETS 1\\n'
    ...                     'BEGIN_DATA\\n1 95.0\\nEND_DATA\\n')
    >>> table.fields, table.column("LAB_L").tolist()
    (('SAMPLE_ID', 'LAB_L'), [95.0])
    """
    lines = [(number, line.strip()) for number, line in enumerate(text.splitlines(), 1)]
    lines = [(number, line) for number, line in lines if line and not line.startswith("#")]
    if not lines:
        raise CgatsError("empty CGATS file")
    file_type = lines[0][1]
    tables: list[CgatsTable] = []
    table = CgatsTable(file_type)
    section = None  # None, "format" or "data"
    for number, line in lines[1:]:
        words = _split(line, number)
        head = words[0]
        if section == "format":
            if head == "END_DATA_FORMAT":
                section = None
            else:
                table.fields += tuple(words)
        elif section == "data":
            if head == "END_DATA":
                _check_sets(table, number)
                tables.append(table)
                table, section = CgatsTable(file_type), None
            elif len(words) != len(table.fields):
                raise CgatsError(f"line {number}: {len(words)} values for "
                                 f"{len(table.fields)} fields")
            else:
                table.rows.append(tuple(words))
        elif head == "BEGIN_DATA_FORMAT":
            section = "format"
        elif head == "BEGIN_DATA":
            if not table.fields:
                raise CgatsError(f"line {number}: BEGIN_DATA before any DATA_FORMAT")
            section = "data"
        elif head == "KEYWORD":
            continue  # declares a keyword that a later line sets
        else:
            table.keywords[head] = " ".join(words[1:])
    if section is not None:
        raise CgatsError(f"unclosed {'DATA_FORMAT' if section == 'format' else 'DATA'} section")
    if not tables:
        raise CgatsError("no DATA section")
    return tables


def _split(line: str, number: int) -> list[str]:
    """The words of a line, quoted strings kept whole (their quotes removed)."""
    try:
        return shlex.split(line, comments=True)
    except ValueError as error:
        raise CgatsError(f"line {number}: {error}") from None


def _check_sets(table: CgatsTable, number: int) -> None:
    declared = table.keywords.get("NUMBER_OF_SETS")
    if declared is not None and int(declared) != len(table.rows):
        raise CgatsError(f"line {number}: NUMBER_OF_SETS {declared} but {len(table.rows)} rows")
