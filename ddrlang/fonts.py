"""TrueType fonts for ``text { ttf ... }``, laid out as POV-Ray 3.7 lays them out.

The font is read with fontTools (imported only when a scene has text); what POV-Ray
takes from it (``source/backend/shape/truetype.cpp``) is kept here:

- the character map: the first subtable of platform 1 (Macintosh), else 3
  (Microsoft), else 0 (Unicode), as POV-Ray searches them for ASCII strings; a
  Microsoft table that lacks a character below 256 is asked for it at 0xF000 on
  (symbol fonts); a character no table maps is glyph 0;
- each glyph's contours in em units (font units over ``unitsPerEm``), walked as
  ``Inside_Glyph`` and ``GlyphIntersect`` walk them: an on-curve point ends a
  straight segment, an off-curve one a quadratic whose far end is the next point,
  or the middle between two off-curve points; a space has no outline;
- the layout of ``ProcessNewTTF``: the first glyph moved so that its box starts at
  x = 0, each next one at the previous advance plus its left side bearing less
  its box's left edge plus the horizontal kerning of the pair (format 0 tables,
  never below ``-unitsPerEm``), and the ``offset`` vector added after each
  character (its z part moves nothing: POV-Ray places glyphs in x and y only).
"""
from __future__ import annotations

import functools
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ddrlang import transforms

#: The rotation POV-Ray gives every text object before its modifiers, in degrees
#: (Parse_TrueType: "to fix cracks in text that lies along an axis").
TEXT_TILT = (0.001, 0.001, 0.001)

#: POV-Ray's search order of character-map platforms for ASCII strings.
_PLATFORMS = (1, 3, 0, 3)
_CMAP_FORMATS = (0, 4, 6)
#: kern subtable coverage bits (the TrueType 'kern' table).
KERN_HORIZONTAL, KERN_MINIMUM, KERN_CROSS_STREAM, KERN_OVERRIDE = 0x1, 0x2, 0x4, 0x8


class FontError(Exception):
    """A font file that cannot be read as a TrueType font."""


@dataclass(frozen=True)
class Glyph:
    """One glyph: its segments (em units) and what the layout takes from it."""

    index: int  # the glyph's id (for kerning)
    starts: np.ndarray  # (k, 2) first point of each segment
    controls: np.ndarray  # (k, 2) a quadratic's control point (a line's middle)
    ends: np.ndarray  # (k, 2) last point
    lines: np.ndarray  # (k,) bool: a straight segment
    box: tuple[int, int, int, int]  # xMin, yMin, xMax, yMax in font units
    advance: int
    bearing: int  # the left side bearing


@dataclass
class Font:
    """A font file: its units, character map, kerning, and glyphs read so far."""

    ttfont: object
    units_per_em: int
    cmap: object  # the fontTools cmap subtable POV-Ray uses, or None
    kerning: list  # (coverage, {(left id, right id): value}) of each format 0 table
    glyphs: dict

    def glyph(self, character: str) -> Glyph:
        code = ord(character)
        index = self._glyph_index(code)
        key = (index, character == " ")
        if key not in self.glyphs:
            self.glyphs[key] = self._read_glyph(index, space=character == " ")
        return self.glyphs[key]

    def _glyph_index(self, code: int) -> int:
        if self.cmap is None:
            return 0
        name = self.cmap.cmap.get(code)
        if name is None and self.cmap.format == 4 and code < 0x100:
            name = self.cmap.cmap.get(code + 0xF000)
        return 0 if name is None else self.ttfont.getGlyphID(name)

    def _read_glyph(self, index: int, space: bool) -> Glyph:
        name = self.ttfont.getGlyphName(index)
        advance, bearing = self.ttfont["hmtx"][name]
        table = self.ttfont["glyf"]
        outline = table[name]
        empty = np.zeros((0, 2))
        if space or outline.numberOfContours == 0:
            return Glyph(index, empty, empty, empty, np.zeros(0, bool), (0, 0, 0, 0), advance,
                         bearing)
        coordinates, ends, flags = outline.getCoordinates(table)
        points = np.array(coordinates, dtype=np.float64).reshape(-1, 2)
        box = (min(outline.xMin, int(points[:, 0].min())), min(outline.yMin,
               int(points[:, 1].min())), max(outline.xMax, int(points[:, 0].max())),
               max(outline.yMax, int(points[:, 1].max())))
        on_curve = (np.array(flags) & 1).astype(bool)
        parts = [_contour_segments(points[start:end + 1] / self.units_per_em,
                                   on_curve[start:end + 1])
                 for start, end in zip([0] + [e + 1 for e in ends[:-1]], ends)]
        starts, controls, finish, lines = (np.concatenate([p[k] for p in parts])
                                           for k in range(4))
        return Glyph(index, starts, controls, finish, lines, box, advance, bearing)

    def kern(self, left: int, right: int) -> tuple[int, int]:
        """The (x, y) kerning of the pair in font units, as ProcessNewTTF sums it
        (it reads every table's pairs with the first table's coverage)."""
        x = y = 0
        minimum_x = minimum_y = -self.units_per_em
        coverage = self.kerning[0][0] if self.kerning else 0
        for _, pairs in self.kerning:
            if not coverage & KERN_HORIZONTAL or (left, right) not in pairs:
                continue
            value = pairs[(left, right)]
            if coverage & KERN_MINIMUM:
                if coverage & KERN_CROSS_STREAM:
                    minimum_y = value
                else:
                    minimum_x = value
            elif coverage & KERN_CROSS_STREAM:
                y = 0 if value == -0x8000 else value if coverage & KERN_OVERRIDE else y + value
            else:
                x = value if coverage & KERN_OVERRIDE else x + value
        return max(x, minimum_x), max(y, minimum_y)


def _contour_segments(points: np.ndarray, on_curve: np.ndarray):
    """(starts, controls, ends, lines) of one closed contour, walked from its first
    point (on or off the curve) as POV-Ray walks it; zero-length lines (after a
    quadratic that ended on the next on-curve point) are left out."""
    count = len(points)
    points = np.vstack([points, points[:1]])
    on_curve = np.append(on_curve, on_curve[0])
    starts, controls, ends, lines = [], [], [], []
    current = points[0]
    for j in range(1, count + 1):
        if on_curve[j]:
            if not np.array_equal(points[j], current):
                starts.append(current)
                controls.append(0.5 * (current + points[j]))
                ends.append(points[j])
                lines.append(True)
            current = points[j]
            continue
        far = points[0] if j == count else points[j + 1]
        if j < count and not on_curve[j + 1]:
            far = 0.5 * (points[j] + far)
        starts.append(current)
        controls.append(points[j])
        ends.append(far)
        lines.append(False)
        current = far
    shape = (-1, 2)
    return (np.array(starts).reshape(shape), np.array(controls).reshape(shape),
            np.array(ends).reshape(shape), np.array(lines, dtype=bool))


@functools.lru_cache(maxsize=16)
def _load(path: str, modified: float) -> Font:
    from fontTools.ttLib import TTFont, TTLibError  # a dependency needed only for text

    logging.getLogger("fontTools").setLevel(logging.ERROR)  # old fonts' odd timestamps
    try:
        ttfont = TTFont(path, lazy=True)
        glyph_count = ttfont["maxp"].numGlyphs
        loca = ttfont["loca"]
        if len(loca.locations) > glyph_count + 1:
            # POV-Ray's fonts list more offsets than glyphs; it reads numGlyphs + 1
            loca.locations = loca.locations[:glyph_count + 1]
        units = int(ttfont["head"].unitsPerEm)
        chosen = None
        for platform in _PLATFORMS:
            chosen = next((t for t in ttfont["cmap"].tables if t.platformID == platform
                           and t.format in _CMAP_FORMATS), None)
            if chosen is not None:
                break
        kerning = []
        if "kern" in ttfont:
            for table in ttfont["kern"].kernTables:
                if getattr(table, "format", 0) != 0:
                    continue
                pairs = {(ttfont.getGlyphID(a), ttfont.getGlyphID(b)): int(v)
                         for (a, b), v in table.kernTable.items()}
                kerning.append((int(table.coverage), pairs))
        ttfont["glyf"]  # read the outlines now, so that a broken table is said here
    except (TTLibError, KeyError, OSError, ValueError, AssertionError) as err:
        raise FontError(str(err) or type(err).__name__) from None
    return Font(ttfont, units, chosen, kerning, {})


@functools.cache
def _tilt() -> np.ndarray:
    return transforms.rotation(TEXT_TILT)


def tilt() -> np.ndarray:
    """The ``3x3`` rotation of TEXT_TILT."""
    return _tilt()[:3, :3].copy()


def tilt_transform() -> np.ndarray:
    """The ``4x4`` transform of TEXT_TILT (a new array)."""
    return _tilt().copy()


def load(path: Path) -> Font:
    """The font at ``path`` (read once per file version)."""
    path = Path(path)
    return _load(str(path.resolve()), path.stat().st_mtime)


def layout(font: Font, string: str, thickness: float, offset: np.ndarray) -> dict:
    """The text shape's parameters: every glyph's segments moved to its place in
    the string (em units, x and y), each segment's glyph, the glyphs' boxes there
    (``(g, 4)``: x min, y min, x max, y max) and the thickness (z from 0)."""
    unit = 1.0 / font.units_per_em
    total = np.zeros(3)
    placed, boxes = [], []
    previous = 0
    for i, character in enumerate(string):
        glyph = font.glyph(character)
        if i == 0:
            shift = np.array([-glyph.box[0] * unit, 0.0])
            total[0] = (glyph.advance - glyph.bearing) * unit
        else:
            kern_x, kern_y = font.kern(previous, glyph.index)
            shift = np.array([total[0] + (glyph.bearing - glyph.box[0] + kern_x) * unit,
                              total[1] + kern_y * unit])
            total[0] += (glyph.advance + kern_x) * unit
        total += offset
        previous = glyph.index
        placed.append((glyph, shift))
        boxes.append(np.array(glyph.box, dtype=np.float64) * unit + np.tile(shift, 2))
    segments = [(g.starts + s, g.controls + s, g.ends + s, g.lines, np.full(len(g.lines), k))
                for k, (g, s) in enumerate(placed)]
    empty = (np.zeros((0, 2)),) * 3 + (np.zeros(0, bool), np.zeros(0, np.int64))
    starts, controls, ends, lines, owner = (
        np.concatenate([s[k] for s in segments] + [empty[k]]) for k in range(5))
    return {"starts": starts, "controls": controls, "ends": ends, "lines": lines,
            "glyph": owner.astype(np.int64), "boxes": np.array(boxes).reshape(-1, 4),
            "thickness": float(thickness)}
