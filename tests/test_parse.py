"""ddrlang.parse: every Level 1 construct and POV-Ray default (docs/language.md, docs/povray-shading.md)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import ddrlang
from colour_cases import COLOUR_EXPRESSIONS, COLOUR_HEADER
from ddrlang.errors import DdrSyntaxError
from ddrlang.scene import Color, Finish, Texture

#: The whole-scene example of docs/language.md (with one comment more).
LEVEL1 = (Path(__file__).resolve().parent / "data" / "level1.ddr").read_text()


def one(text: str, **kw):
    """The only object of a scene."""
    scene = ddrlang.parse(text, **kw)
    assert len(scene.objects) == 1
    return scene.objects[0]


def value(scene, color: Color) -> np.ndarray:
    return color.value(scene.symbols)


def pigment_value(text: str, **kw) -> np.ndarray:
    scene = ddrlang.parse(text, **kw)
    return value(scene, scene.objects[-1].texture.pigment)


# ---- the Level 1 example ----------------------------------------------------------
@pytest.fixture(scope="module")
def level1():
    return ddrlang.parse(LEVEL1, filename="level1.ddr", width=320, height=240)


def test_level1_declared_colours_are_variables(level1):
    assert sorted(level1.colors) == ["Brand", "Lamp", "Skin", "Sky"]
    for name, symbol in level1.colors.items():
        assert symbol.declared and symbol.name == name
        assert level1.symbols[symbol.id] is symbol
    np.testing.assert_array_equal(level1.colors["Sky"].value, [0.4, 0.4, 0.4])
    assert level1.colors["Sky"].scalar_literal
    np.testing.assert_array_equal(level1.colors["Brand"].value, [0.8, 0.05, 0.1])


def test_level1_directives(level1):
    assert level1.colors["Brand"].locked and not level1.colors["Brand"].is_variable
    assert level1.colors["Skin"].weight == 10.0
    assert level1.colors["Lamp"].weight == 1.0 and not level1.colors["Lamp"].locked
    assert level1.working_space == "srgb"


def test_level1_roles(level1):
    roles = {name: s.roles for name, s in level1.colors.items()}
    assert roles == {"Brand": {"pigment"}, "Skin": {"pigment"}, "Lamp": {"light"},
                     "Sky": {"background"}}


def test_level1_literal_spans_are_the_rgb_text(level1):
    for name, text in [("Brand", "rgb <0.80, 0.05, 0.10>"), ("Sky", "rgb 0.4"),
                       ("Lamp", "rgb <1.0, 0.95, 0.9>")]:
        span = level1.colors[name].literal
        assert LEVEL1[span.start:span.end] == text
        assert LEVEL1.splitlines()[span.line - 1][span.column - 1:].startswith(text)


def test_level1_objects(level1):
    kinds = [o.shape.kind for o in level1.objects]
    assert kinds == ["sphere", "box", "cylinder", "plane", "triangle", "sphere"]
    sphere = level1.objects[0]
    assert sphere.shape["radius"] == 1.2
    np.testing.assert_array_equal(sphere.shape["center"], [0, 1.2, 0])
    assert sphere.texture.finish == Finish(phong=0.9, phong_size=60.0, reflection=0.25)


def test_level1_lights_and_background(level1):
    lamp = level1.colors["Lamp"].id
    first, second = level1.lights
    assert first.color == Color(((1.0, lamp),)) and not first.shadowless
    assert second.color == Color(((0.4, lamp),)) and second.shadowless
    np.testing.assert_array_equal(second.position, [-6, 4, -3])
    assert level1.background == Color(((1.0, level1.colors["Sky"].id),))


def test_level1_inline_literals_are_constants(level1):
    plane = level1.objects[3]
    (coef, sid), = plane.texture.pigment.terms
    constant = level1.symbols[sid]
    assert coef == 1.0 and not constant.declared and constant.name is None
    np.testing.assert_array_equal(constant.value, [0.7, 0.7, 0.7])
    reflection = plane.texture.finish.reflection
    assert level1.symbols[reflection.terms[0][1]].roles == {"finish"}


# ---- defaults -----------------------------------------------------------------------
def test_an_object_without_texture_is_black_with_the_default_finish():
    obj = one("sphere { 0, 1 }")
    assert obj.texture == Texture()
    assert obj.texture.pigment.is_black
    assert obj.texture.finish == Finish(ambient=0.1, diffuse=0.6, brilliance=1.0, phong=0.0,
                                        phong_size=40.0, specular=0.0, roughness=0.05,
                                        metallic=0.0, reflection=0.0, emission=0.0)


def test_global_settings_defaults():
    scene = ddrlang.parse("sphere { 0, 1 }")
    assert scene.settings.max_trace_level == 5
    assert scene.settings.adc_bailout == 1 / 255
    (coef, sid), = scene.settings.ambient_light.terms
    assert coef == 1.0 and scene.symbols[sid].roles == {"ambient_light"}
    np.testing.assert_array_equal(scene.symbols[sid].value, [1, 1, 1])
    assert scene.background.is_black
    assert scene.working_space == "srgb"


def test_global_settings_values():
    scene = ddrlang.parse("#declare A = rgb 0.2;\nglobal_settings { assumed_gamma 1.0 "
                          "ambient_light A max_trace_level 7 adc_bailout 0.01 }\nsphere {0,1}")
    assert scene.settings.max_trace_level == 7
    assert scene.settings.adc_bailout == 0.01
    assert scene.settings.ambient_light == Color(((1.0, scene.colors["A"].id),))
    assert scene.colors["A"].roles == {"ambient_light"}


def test_default_camera():
    camera = ddrlang.parse("sphere { 0, 1 }").camera
    np.testing.assert_array_equal(camera.location, [0, 0, 0])
    np.testing.assert_array_equal(camera.direction, [0, 0, 1])
    np.testing.assert_array_equal(camera.right, [1.33, 0, 0])
    np.testing.assert_array_equal(camera.up, [0, 1, 0])


def test_camera_angle_sets_the_direction_length():
    camera = ddrlang.parse("camera { right x*2 angle 90 }").camera
    np.testing.assert_allclose(camera.direction, [0, 0, 0.5 * 2 / math.tan(math.radians(45))])


def test_camera_look_at_basis():
    camera = ddrlang.parse(
        "camera { location <0, 2, -6> look_at <0, 0.8, 0> right x*image_width/image_height "
        "angle 45 }", width=400, height=200).camera
    d = np.array([0, -1.2, 6]) / np.linalg.norm([0, -1.2, 6])
    right_length = 2.0
    direction_length = 0.5 * right_length / math.tan(math.radians(22.5))
    np.testing.assert_allclose(camera.direction, d * direction_length)
    right = np.cross([0, 1, 0], d)
    np.testing.assert_allclose(camera.right, right / np.linalg.norm(right) * right_length)
    np.testing.assert_allclose(camera.up, np.cross(d, camera.right / right_length), atol=1e-15)
    np.testing.assert_allclose(camera.location, [0, 2, -6])


def test_camera_sky_and_up():
    camera = ddrlang.parse("camera { location <0, 0, 0> sky z up y*2 look_at <1, 0, 0> }").camera
    np.testing.assert_allclose(camera.direction, [1, 0, 0])
    np.testing.assert_allclose(camera.right, [0, 1.33, 0])  # z x x = y
    np.testing.assert_allclose(camera.up, [0, 0, 2])


# ---- finishes -------------------------------------------------------------------------
@pytest.mark.parametrize("item,field,expected", [
    ("ambient 0.3", "ambient", 0.3),
    ("diffuse 0.7", "diffuse", 0.7),
    ("brilliance 2", "brilliance", 2.0),
    ("phong 0.5", "phong", 0.5),
    ("phong_size 80", "phong_size", 80.0),
    ("specular 0.4", "specular", 0.4),
    ("roughness 0.01", "roughness", 0.01),
    ("metallic 0.5", "metallic", 0.5),
    ("metallic", "metallic", 1.0),
    ("reflection 0.25", "reflection", 0.25),
    ("emission 2", "emission", 2.0),
])
def test_finish_keyword(item, field, expected):
    finish = one(f"sphere {{ 0, 1 finish {{ {item} }} }}").texture.finish
    assert getattr(finish, field) == expected
    assert finish == Finish(**{field: expected})


@pytest.mark.parametrize("field,role", [("ambient", "finish"), ("reflection", "finish"),
                                        ("emission", "emission")])
def test_finish_colour_items_are_colours_with_roles(field, role):
    scene = ddrlang.parse(f"#declare C = rgb <0.1, 0.2, 0.3>;\n"
                          f"sphere {{ 0, 1 finish {{ {field} C * 2 }} }}")
    assert getattr(scene.objects[0].texture.finish, field) == Color(((2.0, scene.colors["C"].id),))
    assert scene.colors["C"].roles == {role}


def test_declared_finish_is_copied_and_modified():
    scene = ddrlang.parse("#declare F = finish { phong 1 diffuse 0.2 }\n"
                          "sphere { 0, 1 finish { F diffuse 0.5 } }\nsphere { 0, 1 finish { F } }")
    assert scene.objects[0].texture.finish == Finish(phong=1.0, diffuse=0.5)
    assert scene.objects[1].texture.finish == Finish(phong=1.0, diffuse=0.2)


def test_a_second_finish_modifies_the_first():
    finish = one("sphere { 0, 1 finish { ambient 1 diffuse 0 } finish { ambient 0.5 } }").texture.finish
    assert finish == Finish(ambient=0.5, diffuse=0.0)


def test_texture_replaces_the_texture():
    obj = one("sphere { 0, 1 finish { ambient 1 } texture { pigment { rgb 1 } } }")
    assert obj.texture.finish == Finish()


def test_declared_texture_and_pigment():
    scene = ddrlang.parse("#declare P = pigment { rgb <1, 0, 0> }\n"
                          "#declare T = texture { pigment { P } finish { phong 1 } }\n"
                          "sphere { 0, 1 texture { T } }")
    texture = scene.objects[0].texture
    np.testing.assert_array_equal(value(scene, texture.pigment), [1, 0, 0])
    assert texture.finish == Finish(phong=1.0)


# ---- colours ----------------------------------------------------------------------------
@pytest.mark.parametrize("pigment,expected", COLOUR_EXPRESSIONS)
def test_colour_expressions(pigment, expected):
    text = COLOUR_HEADER + f"sphere {{ 0, 1 pigment {{ {pigment} }} }}"
    np.testing.assert_allclose(pigment_value(text, width=320, height=240), expected,
                               rtol=1e-15, atol=1e-17)


@pytest.mark.parametrize("text", [
    "#declare C = 2 * rgb 1;",
    "#declare C = rgb 1 + rgb 2;",
    "#declare C = (rgb 1) * 2;",
    "#declare C = -rgb 1;",
    "sphere { 0, 1 pigment { 0.5 * A } }",
    "sphere { 0, 1 pigment { (A + B) * 0.5 } }",
    "sphere { 0, 1 pigment { -A } }",
])
def test_colour_forms_povray_rejects_are_syntax_errors(text):
    # povray 3.7 fails to parse each of these (checked by hand), so ddrc rejects them
    with pytest.raises(DdrSyntaxError):
        ddrlang.parse(COLOUR_HEADER + text)


@pytest.mark.parametrize("pigment", ["Sky", "color Sky", "colour Sky", "rgb 0.4", "P",
                                     "color rgb 0.4", "Sky * 1"])
def test_pigment_forms(pigment):
    text = (f"#declare Sky = rgb 0.4;\n#declare P = pigment {{ Sky }}\n"
            f"sphere {{ 0, 1 pigment {{ {pigment} }} }}")
    np.testing.assert_array_equal(pigment_value(text), [0.4, 0.4, 0.4])


@pytest.mark.parametrize("declaration,multiplier,literal", [
    ("rgb <1, 0.95, 0.9>", 1.0, "rgb <1, 0.95, 0.9>"),
    ("rgb <1, 0.95, 0.9> * 0.5", 0.5, "rgb <1, 0.95, 0.9>"),
    ("rgb <1, 0.95, 0.9> / 2", 0.5, "rgb <1, 0.95, 0.9>"),
    ("rgb <1, 0.95, 0.9> * 0.5 / 2", 0.25, "rgb <1, 0.95, 0.9>"),
    ("color rgb <1, 0.95, 0.9>", 1.0, "rgb <1, 0.95, 0.9>"),
    ("colour rgb 0.5 * 4", 4.0, "rgb 0.5"),
    ("rgb (<1, 2, 3> / 4)", 1.0, "rgb (<1, 2, 3> / 4)"),
])
def test_declared_colour_variable(declaration, multiplier, literal):
    text = f"#declare Lamp = {declaration};\nlight_source {{ 0, Lamp }}"
    scene = ddrlang.parse(text)
    lamp = scene.colors["Lamp"]
    assert lamp.multiplier == multiplier
    assert text[lamp.literal.start:lamp.literal.end] == literal
    assert scene.lights[0].color == Color(((1.0, lamp.id),))


def test_alias_of_a_declared_colour_is_an_expression_not_a_variable():
    scene = ddrlang.parse("#declare Lamp = rgb <1, 0.95, 0.9>;\n#declare Dim = Lamp * 0.4;\n"
                          "light_source { 0, Dim }")
    assert list(scene.colors) == ["Lamp"]
    assert scene.lights[0].color == Color(((0.4, scene.colors["Lamp"].id),))


def test_declared_sum_of_colours_is_an_expression_not_a_variable():
    scene = ddrlang.parse(COLOUR_HEADER + "#declare C = A + B * 2;\nsphere { 0, 1 pigment { C } }")
    assert sorted(scene.colors) == ["A", "B"]
    a, b = scene.colors["A"].id, scene.colors["B"].id
    assert scene.objects[0].texture.pigment == Color(((1.0, a), (2.0, b)))


def test_literal_sum_inside_rgb_is_one_literal():
    text = "#declare C = rgb x + y;\nsphere { 0, 1 pigment { C } }"
    c = ddrlang.parse(text).colors["C"]
    np.testing.assert_array_equal(c.value, [1, 1, 0])
    assert text[c.literal.start:c.literal.end] == "rgb x + y"


def test_identical_constants_share_one_symbol():
    scene = ddrlang.parse("sphere { 0, 1 pigment { rgb 0.5 } }\nbox { 0, 1 pigment { rgb <.5,.5,.5> } }")
    assert scene.objects[0].texture.pigment == scene.objects[1].texture.pigment


def test_unused_colours_have_no_roles():
    scene = ddrlang.parse("#declare Unused = rgb 1;\n#declare InObject = rgb 0.5;\n"
                          "#declare Thing = sphere { 0, 1 pigment { InObject } }\nsphere { 0, 1 }")
    assert scene.colors["Unused"].roles == set()
    assert scene.colors["InObject"].roles == set()


def test_colour_in_two_roles():
    scene = ddrlang.parse("#declare C = rgb 0.5;\nlight_source { 0, C }\nsphere { 0, 1 pigment { C } }")
    assert scene.colors["C"].roles == {"light", "pigment"}


# ---- expressions ----------------------------------------------------------------------
@pytest.mark.parametrize("expression,expected", [
    ("1", 1.0), (".5", 0.5), ("1.", 1.0), ("1e-3", 0.001), ("2.5E+2", 250.0),
    ("1 + 2 * 3", 7.0), ("(1 + 2) * 3", 9.0), ("-2 - -3", 1.0), ("+2", 2.0),
    ("8 / 4 / 2", 1.0), ("3 - 1 - 1", 1.0), ("R * 2", 2.4), ("image_width / image_height", 4 / 3),
])
def test_float_expressions(expression, expected):
    obj = one(f"#declare R = 1.2;\nsphere {{ 0, {expression} }}")
    assert obj.shape["radius"] == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize("expression,expected", [
    ("<1, 2, 3>", [1, 2, 3]), ("< -1 , -2,-3 >", [-1, -2, -3]), ("x", [1, 0, 0]),
    ("y", [0, 1, 0]), ("z", [0, 0, 1]), ("2", [2, 2, 2]), ("x + y * 2", [1, 2, 0]),
    ("<1, 2, 3> * <2, 2, 2>", [2, 4, 6]), ("<R, R * 2, -R>", [1.2, 2.4, -1.2]),
    ("-<1, 2, 3>", [-1, -2, -3]), ("<1, 2, 3> / 2", [0.5, 1, 1.5]),
    ("<1,\n 2, /* c */ 3>", [1, 2, 3]),
])
def test_vector_expressions(expression, expected):
    obj = one(f"#declare R = 1.2;\nsphere {{ {expression}, 1 }}")
    np.testing.assert_allclose(obj.shape["center"], expected, rtol=1e-15)


# ---- shapes ----------------------------------------------------------------------------------
def test_plane_normal_is_normalised():
    plane = one("plane { <0, 2, 0>, 3 }").shape
    np.testing.assert_array_equal(plane["normal"], [0, 1, 0])
    assert plane["distance"] == 3.0


def test_box_corners_are_sorted():
    box = one("box { <1, -1, 3>, <-1, 2, 0> }").shape
    np.testing.assert_array_equal(box["corner1"], [-1, -1, 0])
    np.testing.assert_array_equal(box["corner2"], [1, 2, 3])


def test_cylinder_and_open():
    closed = one("cylinder { 0, y, 0.5 }").shape
    assert not closed["open"] and closed["radius"] == 0.5
    assert one("cylinder { 0, y, 0.5 open }").shape["open"]


def test_triangle():
    tri = one("triangle { 0, x, y }").shape
    np.testing.assert_array_equal(np.stack([tri["a"], tri["b"], tri["c"]]),
                                  [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


# ---- transforms -------------------------------------------------------------------------------
def apply(matrix, point):
    return (matrix @ np.append(point, 1.0))[:3]


@pytest.mark.parametrize("rotation,point,expected", [
    ("<90, 0, 0>", [0, 1, 0], [0, 0, 1]),    # POV-Ray's matrix: y -> z
    ("<0, 90, 0>", [1, 0, 0], [0, 0, -1]),   # x -> -z
    ("<0, 0, 90>", [1, 0, 0], [0, 1, 0]),    # x -> y
])
def test_rotation_about_one_axis(rotation, point, expected):
    matrix = one(f"sphere {{ 0, 1 rotate {rotation} }}").transform
    np.testing.assert_allclose(apply(matrix, point), expected, atol=1e-15)


def test_rotate_applies_x_then_y_then_z():
    combined = one("sphere { 0, 1 rotate <30, 40, 50> }").transform
    steps = one("sphere { 0, 1 rotate x*30 rotate y*40 rotate z*50 }").transform
    np.testing.assert_allclose(combined, steps, atol=1e-15)


def test_modifiers_apply_in_order():
    ts = one("sphere { 0, 1 translate x scale 2 }").transform
    st = one("sphere { 0, 1 scale 2 translate x }").transform
    np.testing.assert_allclose(apply(ts, [0, 0, 0]), [2, 0, 0])
    np.testing.assert_allclose(apply(st, [0, 0, 0]), [1, 0, 0])


def test_scale_zero_component_becomes_one_with_a_warning():
    scene = ddrlang.parse("sphere { 0, 1 scale <2, 0, 3> }")
    np.testing.assert_array_equal(np.diag(scene.objects[0].transform), [2, 1, 3, 1])
    assert any("scale component of 0" in w and ":1:15:" in w for w in scene.warnings)


def test_float_promotes_to_a_vector_in_scale_and_translate():
    matrix = one("sphere { 0, 1 scale 2 translate 1 }").transform
    np.testing.assert_allclose(apply(matrix, [1, 1, 1]), [3, 3, 3])


# ---- unions and declared objects ----------------------------------------------------------------
@pytest.mark.parametrize("kind", ["union", "merge", "intersection", "difference"])
def test_a_group_of_no_objects_draws_nothing_with_povrays_warning(kind):
    scene = ddrlang.parse(f"{kind} {{ pigment {{ rgb 1 }} }}\nsphere {{ 0, 1 }}")
    assert [obj.shape.kind for obj in scene.objects] == ["sphere"]
    assert any(f"{kind} with no objects" in w and ":1:1:" in w for w in scene.warnings)


def test_union_transforms_apply_after_the_childrens_own():
    scene = ddrlang.parse("union { sphere { 0, 1 translate x } sphere { 0, 1 } rotate z*90 }")
    np.testing.assert_allclose(apply(scene.objects[0].transform, [0, 0, 0]), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(apply(scene.objects[1].transform, [0, 0, 0]), [0, 0, 0], atol=1e-15)


def test_union_texture_goes_to_children_without_a_texture():
    # Checked against povray 3.7: a child's own pigment makes it a texture, so the
    # union's finish does not reach it (it keeps the default finish).
    scene = ddrlang.parse("""
        #declare A = rgb <1, 0, 0>;
        #declare B = rgb <0, 0, 1>;
        union {
            sphere { 0, 1 }
            sphere { x, 1 pigment { B } }
            union { sphere { y, 1 } }
            pigment { A } finish { ambient 1 }
        }""")
    plain, own, nested = scene.objects
    a, b = scene.colors["A"].id, scene.colors["B"].id
    assert plain.texture == Texture(Color(((1.0, a),)), Finish(ambient=1.0))
    assert nested.texture == plain.texture
    assert own.texture == Texture(Color(((1.0, b),)), Finish())


def test_object_copies_a_declared_object_with_modifiers():
    scene = ddrlang.parse("#declare Ball = sphere { 0, 1 pigment { rgb 1 } }\n"
                          "object { Ball translate x }\nobject { Ball finish { phong 1 } }")
    moved, shiny = scene.objects
    np.testing.assert_allclose(apply(moved.transform, [0, 0, 0]), [1, 0, 0])
    assert moved.texture.finish == Finish()
    np.testing.assert_allclose(apply(shiny.transform, [0, 0, 0]), [0, 0, 0])
    assert shiny.texture.finish == Finish(phong=1.0)
    np.testing.assert_array_equal(value(scene, shiny.texture.pigment), [1, 1, 1])


def test_declared_union_gets_the_objects_pigment():
    scene = ddrlang.parse("#declare U = union { sphere { 0, 1 } box { 0, 1 } }\n"
                          "object { U pigment { rgb x } }")
    for obj in scene.objects:
        np.testing.assert_array_equal(value(scene, obj.texture.pigment), [1, 0, 0])


def test_object_with_an_inline_object():
    obj = one("object { sphere { 0, 1 } scale 2 }")
    np.testing.assert_array_equal(np.diag(obj.transform), [2, 2, 2, 1])


# ---- lights ---------------------------------------------------------------------------------------
def test_light_options():
    scene = ddrlang.parse("light_source { <1, 2, 3>, rgb 1 fade_distance 4 fade_power 2 shadowless }")
    light, = scene.lights
    assert (light.fade_distance, light.fade_power, light.shadowless) == (4.0, 2.0, True)
    np.testing.assert_array_equal(light.position, [1, 2, 3])


# ---- directives -------------------------------------------------------------------------------------
def test_directives_before_and_after_declarations_and_remarks():
    scene = ddrlang.parse("// ddr: lock A, B   (both)\n#declare A = rgb 1;\n#declare B = rgb 0.5;\n"
                          "#declare C = rgb 0.2;\n// ddr: weight C 2.5\n// ddr: working-space rec2020\n"
                          "// an ordinary comment: ddr: lock nothing\nsphere { 0, 1 }")
    assert scene.colors["A"].locked and scene.colors["B"].locked and not scene.colors["C"].locked
    assert scene.colors["C"].weight == 2.5
    assert scene.working_space == "rec2020"


@pytest.mark.parametrize("space", ["srgb", "p3", "adobergb", "rec2020", "crt"])
def test_working_spaces(space):
    assert ddrlang.parse(f"// ddr: working-space {space}\nsphere {{ 0, 1 }}").working_space == space


# ---- files and misc -------------------------------------------------------------------------------------
def test_load_reads_a_file_and_names_it(tmp_path):
    path = tmp_path / "scene.ddr"
    path.write_text(LEVEL1)
    scene = ddrlang.load(path, width=64, height=48)
    assert scene.filename == str(path) and (scene.width, scene.height) == (64, 48)
    assert scene.colors["Brand"].literal.filename == str(path)


def test_missing_version_is_a_warning():
    assert any("#version 3.7" in w for w in ddrlang.parse("sphere { 0, 1 }").warnings)
    assert ddrlang.parse("#version 3.7;\nsphere { 0, 1 }").warnings == []


def test_comments_are_ignored():
    scene = ddrlang.parse("/* block\ncomment */ sphere { 0, /* inline */ 1 } // line\n")
    assert len(scene.objects) == 1


def test_parse_is_deterministic():
    a, b = ddrlang.parse(LEVEL1), ddrlang.parse(LEVEL1)
    assert [s.value.tolist() for s in a.symbols] == [s.value.tolist() for s in b.symbols]
    assert [o.texture for o in a.objects] == [o.texture for o in b.objects]


def test_names_may_start_like_keywords():
    scene = ddrlang.parse("#declare xx = 1;\n#declare sphere_r = 2;\n#declare rgb2 = rgb 0.5;\n"
                          "sphere { xx, sphere_r pigment { rgb2 } }")
    assert scene.objects[0].shape["radius"] == 2.0
    assert "rgb2" in scene.colors


def test_the_parser_is_built_once():
    from ddrlang import parser
    assert parser._parser() is parser._parser()


def test_importing_ddrlang_does_not_build_the_parser():
    import subprocess
    import sys
    code = "import ddrlang, ddrlang.rewrite, sys; print('lark' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=Path(__file__).resolve().parent.parent)
    assert out.stdout.strip() == "False"


def test_a_byte_order_mark_is_blank(tmp_path):
    path = tmp_path / "bom.ddr"
    path.write_bytes(b"\xef\xbb\xbf#version 3.7;\r\nsphere { 0, 1 }\r\n")
    assert len(ddrlang.load(path).objects) == 1


def test_a_pigment_of_named_components_alone_is_that_colour():
    """POV-Ray reads ``pigment { red 0.75 green 0.5 }`` as ``color red 0.75 green 0.5``
    (interior/ballbox1.pov, inside a difference)."""
    scene = ddrlang.parse("sphere { 0, 1 pigment { red 0.75 green 0.5 blue 0.85 } }"
                          "sphere { 0, 1 pigment { green 0.6 } }")
    values = [scene.symbols[o.texture.pigment.terms[0][1]].value for o in scene.objects]
    np.testing.assert_array_equal(values, [[0.75, 0.5, 0.85], [0.0, 0.6, 0.0]])
