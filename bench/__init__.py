"""Benchmarks of ddrc (docs/benchmarks.md).

They measure ddrc as the ``ddrc`` command runs it, so OpenBLAS gets the command's
setting before any benchmark imports numpy (``ddrlang.cli.BLAS_THREADS``).
"""
import os

from ddrlang.cli import BLAS_THREADS

for _name, _value in BLAS_THREADS.items():
    os.environ.setdefault(_name, _value)
