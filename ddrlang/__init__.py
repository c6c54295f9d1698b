"""ddrlang: the front end: text -> Scene, and the rewriter (Scene + new colours -> text).

``parse``/``load`` turn text into a :class:`~ddrlang.scene.Scene`;
``rewrite`` puts new colour values back into the text, editing nothing else.
"""
from ddrlang.errors import DdrError

__all__ = ["DdrError", "Scene", "parse", "load", "read_text", "rewrite"]


def __getattr__(name):
    # The parser builds a lark grammar on first use; importing ddrlang for its
    # errors should not pay for it, and the ddrc command must be able to set up
    # OpenBLAS before numpy (which the Scene needs) is first imported.
    if name == "Scene":
        from ddrlang.scene import Scene
        return Scene
    if name in ("parse", "load", "read_text"):
        from ddrlang import parser
        return getattr(parser, name)
    if name == "rewrite":
        from ddrlang.rewrite import rewrite
        return rewrite
    raise AttributeError(f"module 'ddrlang' has no attribute {name!r}")
