"""Colour expressions ddrc accepts, with their values: test_parse checks the values,
test_examples_povray checks that povray reads each one to the same colour.
``A`` and ``B`` are declared by ``COLOUR_HEADER``."""

COLOUR_HEADER = "#declare A = rgb <0.2, 0.4, 0.6>;\n#declare B = rgb 0.1;\n"

#: (pigment text, rgb value)
COLOUR_EXPRESSIONS = [
    ("rgb <0.1, 0.2, 0.3>", [0.1, 0.2, 0.3]),
    ("rgb 0.5", [0.5, 0.5, 0.5]),
    ("color rgb <0.1, 0.2, 0.3>", [0.1, 0.2, 0.3]),
    ("colour rgb 0.25", [0.25, 0.25, 0.25]),
    ("rgb <0.1, 0.2, 0.3> * 2", [0.2, 0.4, 0.6]),
    ("rgb <0.2, 0.4, 0.6> / 2", [0.1, 0.2, 0.3]),
    ("rgb 0.5 * 4 / 8", [0.25, 0.25, 0.25]),
    ("rgb <1/2, 2*0.25, (1+1)/4>", [0.5, 0.5, 0.5]),
    ("rgb -0.5 * -1", [0.5, 0.5, 0.5]),
    ("rgb (<1, 2, 3> / 4)", [0.25, 0.5, 0.75]),
    ("rgb <0.1, 0, 0> + <0, 0.2, 0>", [0.1, 0.2, 0]),
    ("rgb x", [1, 0, 0]),
    ("rgb y * 0.5 + z", [0, 0.5, 1]),
    ("rgb <image_width, image_height, 0> / 1000", [0.32, 0.24, 0]),
    ("A", [0.2, 0.4, 0.6]),
    ("color A", [0.2, 0.4, 0.6]),
    ("A * 0.5", [0.1, 0.2, 0.3]),
    ("A / 2", [0.1, 0.2, 0.3]),
    ("A + B", [0.3, 0.5, 0.7]),
    ("A - B", [0.1, 0.3, 0.5]),
    ("B + A * 0.5 - B", [0.1, 0.2, 0.3]),
    ("color 0.5 * A", [0.1, 0.2, 0.3]),
    ("color (A + B) * 0.5", [0.15, 0.25, 0.35]),
    ("colour -A + B * 3", [0.1, -0.1, -0.3]),
    ("colour A * 2", [0.4, 0.8, 1.2]),
]
