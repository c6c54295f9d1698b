"""The memory a compilation will need, estimated before any work, and its limit.

The pixel matrix, the solver's per-pixel arrays and the pictures grow with the
pixels; the rays traced at once grow with one tile, at least one image row of
``width x aa x aa`` samples, on every tracing thread.  The figures below are
measured peaks of ``ddrc.compile`` on the examples (the reflective
``mirror.pov`` on the ``printer`` is the largest), rounded up; the limit is
``--max-memory``, else ``DDRC_MAX_MEMORY``, else :func:`default_limit`.
docs/limits.md, "Memory".
"""
from __future__ import annotations

import os
import re

from ddrlang.errors import DdrUsageError

#: Bytes per pixel: the renderer's pixel matrix, the solver's arrays, the pictures.
PIXEL_BYTES = 256
#: Bytes per ray being traced, on each thread.
RAY_BYTES = 640
#: The renderer's rays per batch (renderer.render.DEFAULT_BATCH_RAYS): a tile holds
#: at least these, or one image row of samples where that is more.
BATCH_RAYS = 1 << 15
#: The most of the memory the default limit asks for: a machine shared with others
#: keeps the rest.
DEFAULT_LIMIT_CAP = 8 << 30
PHYSICAL_SHARE = 0.75
ENVIRONMENT = "DDRC_MAX_MEMORY"
_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}


def default_limit() -> int:
    """The smaller of :data:`DEFAULT_LIMIT_CAP` and a share of the physical memory."""
    try:
        physical = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError):
        return DEFAULT_LIMIT_CAP
    return min(DEFAULT_LIMIT_CAP, int(PHYSICAL_SHARE * physical))


def parse_size(text: str) -> int:
    """``"16G"``, ``"512MiB"``, ``"1000000"`` -> bytes; a DdrUsageError for anything else."""
    match = re.fullmatch(r"\s*(\d+(?:\.\d*)?)\s*([KMGT]?)(?:i?B)?\s*", str(text), re.I)
    if match is None:
        raise DdrUsageError(f"a memory size is a number of bytes with an optional unit "
                            f"K, M, G or T (16G, 512MiB), not '{text}'", "ddrc")
    size = int(float(match.group(1)) * _UNITS[match.group(2).upper()])
    if size < 1:
        raise DdrUsageError(f"a memory limit must be at least 1 byte, not '{text}'", "ddrc")
    return size


def memory_limit(given: int | str | None) -> int:
    """``given`` (bytes, or a size as :func:`parse_size` reads it), else the
    environment's :data:`ENVIRONMENT`, else the default."""
    if isinstance(given, str):
        return parse_size(given)
    if given is not None:
        if not isinstance(given, int) or given < 1:
            raise DdrUsageError(f"--max-memory must be at least 1 byte, not {given}", "ddrc")
        return given
    setting = os.environ.get(ENVIRONMENT)
    return parse_size(setting) if setting else default_limit()


def tracing_threads() -> int:
    """The CPUs this process may run on (renderer.render.worker_count's default)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def estimated_bytes(width: int, height: int, aa: int) -> int:
    """The peak memory of a compilation at this size."""
    rays_per_thread = max(BATCH_RAYS, width * aa * aa)
    return width * height * PIXEL_BYTES + tracing_threads() * rays_per_thread * RAY_BYTES


def check_memory(width: int, height: int, aa: int, limit: int) -> None:
    """A DdrUsageError, naming the estimate and the largest size that fits, when the
    compilation would need more than ``limit`` bytes."""
    need = estimated_bytes(width, height, aa)
    if need <= limit:
        return
    message = (f"--width {width} --height {height} --aa {aa} needs about {size_text(need)} "
               f"of memory, more than the limit of {size_text(limit)} (--max-memory or "
               f"{ENVIRONMENT} sets it)")
    if estimated_bytes(1, 1, 1) > limit:
        raise DdrUsageError(f"{message}: even a 1x1 image needs "
                            f"{size_text(estimated_bytes(1, 1, 1))}", "ddrc")
    if estimated_bytes(1, 1, aa) > limit:
        largest_aa = _largest(lambda a: estimated_bytes(1, 1, a) <= limit)
        raise DdrUsageError(f"{message}: the largest --aa that fits is {largest_aa}", "ddrc")
    scale = _largest(lambda w: estimated_bytes(w, max(1, w * height // width), aa) <= limit)
    raise DdrUsageError(f"{message}: the largest image of this shape that fits is "
                        f"{scale}x{max(1, scale * height // width)}", "ddrc")


def _largest(fits) -> int:
    """The largest n >= 1 with ``fits(n)`` (``fits`` true at 1, monotone)."""
    low, high = 1, 2
    while fits(high):
        low, high = high, high * 2
    while high - low > 1:
        middle = (low + high) // 2
        low, high = (middle, high) if fits(middle) else (low, middle)
    return low


def size_text(size: int) -> str:
    """``8589934592`` -> ``'8 GiB'``."""
    for unit, factor in (("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if size >= factor:
            return f"{size / factor:.3g} {unit}"
    return f"{size} bytes"
