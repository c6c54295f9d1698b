"""Syntax errors in words: lark's terminal names -> what a user types.

``describe_expected`` turns the parser's set of acceptable terminals into a
short list ("'}', a modifier or an object"); ``explain`` names common mistakes
by example, with lark's ``UnexpectedInput.match_examples``.
"""
from __future__ import annotations

from lark import Lark, Token, UnexpectedInput

_NAMED = {
    "NAME": "a name",
    "NUMBER": "a number",
    "VECTOR_LITERAL": "a vector",
    "DIRECTIVE": "a directive",
    "$END": "the end of the file",
}

#: Terminals that can start an expression: listed as one item.
_EXPRESSION_START = {"NAME", "NUMBER", "VECTOR_LITERAL", "VEC_OPEN", "PAREN_OPEN", "MINUS", "PLUS",
                     "RGB", "COLOR", "COLOUR", "X", "Y", "Z", "U", "V", "IMAGE_WIDTH", "IMAGE_HEIGHT"}
_MODIFIERS = {"PIGMENT", "FINISH", "TEXTURE", "TRANSLATE", "ROTATE", "SCALE", "OPEN"}
_STATEMENTS = {"__ANON", "GLOBAL_SETTINGS", "CAMERA", "LIGHT_SOURCE", "BACKGROUND"}

_MAX_ITEMS = 8

#: (mistake, examples of it): ``match_examples`` finds the one whose parser state
#: matches the error's.
_EXAMPLES = {
    "missing ';' after a #declare": [
        "#declare A = 1 #declare B = 2;",
        "#declare A = rgb 1 sphere { 0, 1 }",
        "#declare A = <1, 2, 3> camera { }",
        "#declare A = rgb <1, 2, 3> #declare B = 2;",
        "#declare A = B #declare B = 2;",
        "#declare A = <B, 2, 3> #declare B = 2;",
        "#declare A = (2) #declare B = 2;",
    ],
    "missing '=' in a #declare": [
        "#declare A rgb 1;",
        "#declare A 1;",
    ],
    "missing '{' after the object's keyword": [
        "sphere 0, 1 }",
        "box <0, 0, 0>, 1 }",
    ],
    "'rgb' and 'color' start a colour; they cannot follow an operator or stand in "
    "parentheses (declare the colour and use its name)": [
        "#declare A = 2 * rgb 1;",
        "#declare A = B + rgb 1;",
        "#declare A = B - color rgb 1;",
        "#declare A = (rgb 1);",
        "#declare A = -rgb 1;",
        "#declare A = <rgb 1, 0, 0>;",
        "sphere { 0, 1 pigment { A + rgb 1 } }",
        "sphere { 0, 1 pigment { A * rgb 1 } }",
        "light_source { 0, A + rgb 1 }",
        "background { A * rgb 1 }",
        "sphere { 0, 1 finish { ambient 2 * rgb 1 } }",
    ],
    "a pigment's colour starts with a name, 'rgb' or 'color' (as in POV-Ray: "
    "write 'color 0.5 * A')": [
        "sphere { 0, 1 pigment { 0.5 } }",
        "sphere { 0, 1 pigment { 0.5 * A } }",
        "sphere { 0, 1 pigment { (A) } }",
        "sphere { 0, 1 pigment { -A } }",
        "sphere { 0, 1 pigment { <1, 0, 0> } }",
    ],
    "missing '}'": [
        "sphere { <0, 0, 0>, 1 pigment { rgb 1 }",
        "camera { location <0, 0, -1> ",
    ],
}


def _words(parser: Lark) -> dict[str, str]:
    cache = getattr(parser, "_ddr_words", None)
    if cache is None:
        cache = {}
        for term in parser.terminals:
            pattern = term.pattern
            if term.name in _NAMED:
                cache[term.name] = _NAMED[term.name]
            elif pattern.type == "str":
                cache[term.name] = f"'{pattern.value}'"
            else:
                cache[term.name] = term.name.lower()
        cache.update(_NAMED)
        parser._ddr_words = cache
    return cache


def _objects(parser: Lark) -> set[str]:
    """The keywords that start an object: the first terminal of each
    alternative of the grammar's ``object`` rule (a new shape is one more)."""
    cache = getattr(parser, "_ddr_objects", None)
    if cache is None:
        alternatives = {rule.expansion[0].name for rule in parser.rules
                        if rule.origin.name == "object"}
        cache = {rule.expansion[0].name for rule in parser.rules
                 if rule.origin.name in alternatives and rule.expansion[0].is_term}
        parser._ddr_objects = cache
    return cache


def describe_token(token: Token) -> str:
    if token.type in ("NAME", "NUMBER"):
        return f"'{token}'"
    if token.type == "$END":
        return "end of file"
    return f"'{token}'"


def describe_expected(expected: set[str], parser: Lark) -> str:
    words = _words(parser)
    expected = set(expected)
    items: list[str] = []
    if {"NAME", "NUMBER"} <= expected:
        expected -= _EXPRESSION_START
        items.append("an expression")
    objects = _objects(parser)
    if len(expected & objects) >= 5:
        expected -= objects
        items.append("an object")
    if len(expected & _MODIFIERS) >= 5:
        expected -= _MODIFIERS
        items.append("a modifier (pigment, finish, texture, translate, rotate, scale)")
    named = sorted(words.get(name, name.lower()) for name in expected
                   if not name.startswith("__"))
    items = named + items
    if len(items) > _MAX_ITEMS:
        items = items[:_MAX_ITEMS] + ["..."]
    if not items:
        return ""
    if len(items) == 1:
        return items[0]
    return ", ".join(items[:-1]) + " or " + items[-1]




def explain(err: UnexpectedInput, parser: Lark, parse) -> str | None:
    """The mistake among ``_EXAMPLES`` that fails like ``err``: in the same parser
    state, on the same kind of token.  Each example is read by ``parse`` as a
    scene is (raising lark's UnexpectedInput)."""
    kind = getattr(getattr(err, "token", None), "type", None)
    for label, examples in _EXAMPLES.items():
        for example in examples:
            try:
                parse(example)
            except UnexpectedInput as failure:
                if (failure.state == err.state
                        and getattr(getattr(failure, "token", None), "type", None) == kind
                        and _accepts(failure) == _accepts(err)):
                    return label
            except Exception:  # an example that fails otherwise matches nothing
                continue
    return None


def _accepts(err: UnexpectedInput):
    try:
        return getattr(err, "accepts", None)
    except Exception:  # no parser to ask
        return None
