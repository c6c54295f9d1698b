"""solver: devices (gamuts), projection, perceptual metrics and the DDR iteration.

``fit`` is bound here from ``solver.fit`` (which imports only numpy at module
level; the methods, scipy and colour-science load when ``fit`` runs), so
``import solver`` stays light.  Binding the function here, after the submodule
is imported, also keeps ``solver.fit`` the function and not the module.
"""
from solver.fit import FitResult, FitStatus, IterationRecord, WrittenPrecision, fit

__all__ = ["fit", "FitResult", "FitStatus", "IterationRecord", "WrittenPrecision"]
