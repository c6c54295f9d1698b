"""Benchmarks of ddrc (docs/benchmarks.md).

They measure ddrc as the ``ddrc`` command runs it, so OpenBLAS gets the command's
setting before any benchmark imports numpy (``ddrc.cli.BLAS_THREADS``).
"""
from ddrc.cli import use_blas_threads

use_blas_threads()
