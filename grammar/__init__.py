"""The .ddr grammar (``ddr.lark``), shipped as package data.

This folder is the only place the language's syntax is defined.
"""
from importlib.resources import files

GRAMMAR_PATH = files(__name__) / "ddr.lark"


def grammar_text() -> str:
    """Return the text of ``ddr.lark``."""
    return GRAMMAR_PATH.read_text(encoding="utf-8")
