"""ddrc: Device-Directed Rendering for POV-Ray scenes, as a library and a command.

The one package that sees every stage: :func:`compile` runs
text -> Scene (``ddrlang``) -> PixelExpressions (``renderer``) -> fit
(``solver``) -> text, and the ``ddrc`` command (``ddrc.cli``), the report and
the pictures are built on it.  ``import ddrc`` loads none of the stages: the
command must set up OpenBLAS before numpy is first imported.
"""
__all__ = ["compile", "CompileResult", "Settings"]


def __getattr__(name):
    if name in __all__:
        from ddrc import pipeline
        return getattr(pipeline, name)
    raise AttributeError(f"module 'ddrc' has no attribute {name!r}")
