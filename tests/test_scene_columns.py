"""renderer.scene_columns: the objects' attributes as columns, whatever objects have
attributes other than Object's defaults and wherever they stand among the others
(the columns of the plain objects before the first such one are made whole)."""
import numpy as np
import pytest

import ddrlang
from renderer.scene_columns import ObjectColumns, distinct_by_identity

PLAIN = "sphere { <{x}, 0, 5>, 0.3 pigment {{ rgb 1 }} }}"
#: an object with one attribute other than Object's default, by the attribute
UNUSUAL = {
    "clip": "sphere { <{x}, 0, 5>, 0.3 clipped_by {{ plane {{ y, 0 }} }} pigment {{ rgb 1 }} }}",
    "bounds": "sphere { <{x}, 0, 5>, 0.3 bounded_by {{ box {{ -9, 9 }} }} pigment {{ rgb 1 }} }}",
    "no_shadow": "sphere { <{x}, 0, 5>, 0.3 pigment {{ rgb 1 }} no_shadow }}",
    "flags": "sphere { <{x}, 0, 5>, 0.3 pigment {{ rgb 1 }} no_image }}",
    "interior_texture": ("sphere { <{x}, 0, 5>, 0.3 pigment {{ rgb 1 }} "
                         "interior_texture {{ pigment {{ rgb 0.5 }} }} }}"),
    "features": "sphere { <{x}, 0, 5>, 0.3 pigment {{ rgb 1 }} photons {{ target }} }}",
}
#: whether an object has the attribute, by the attribute
HAS = {"clip": lambda o: o.clip is not None, "bounds": lambda o: bool(o.bounds),
       "no_shadow": lambda o: not o.casts_shadow, "flags": lambda o: bool(o.flags),
       "interior_texture": lambda o: o.interior_texture is not None,
       "features": lambda o: bool(o.features)}
COLUMNS = {"kinds": lambda o: o.shape.kind, "params": lambda o: o.shape.params,
           "transforms": lambda o: o.transform, "textures": lambda o: o.texture,
           "clips": lambda o: o.clip, "bounds": lambda o: o.bounds,
           "features": lambda o: o.features, "flags": lambda o: o.flags,
           "interior_textures": lambda o: o.interior_texture}


def _scene(statements: list[str]):
    text = "#version 3.7;\ncamera { location <0, 0, -5> look_at 0 }\n" + "\n".join(
        statement.replace("{x}", str(0.1 * k)).replace("{{", "{").replace("}}", "}")
        for k, statement in enumerate(statements))
    return ddrlang.parse(text, "columns.pov")


@pytest.mark.parametrize("attribute", UNUSUAL)
@pytest.mark.parametrize("place", [0, 2, 4])
def test_columns_are_the_objects_attributes(attribute, place):
    statements = [PLAIN] * 5
    statements[place] = UNUSUAL[attribute]
    objects = _scene(statements).objects
    columns = ObjectColumns.of(objects)
    for name, read in COLUMNS.items():
        column = getattr(columns, name)
        assert len(column) == len(objects)
        for obj, value in zip(objects, column):
            expected = read(obj)
            assert value is expected or (not isinstance(expected, np.ndarray)
                                         and value == expected), (name, place)
    assert columns.casts_shadow.tolist() == [o.casts_shadow for o in objects]
    # the case stands for what it names: that object alone has the attribute
    has = HAS[attribute]
    assert [has(obj) for obj in objects] == [k == place for k in range(len(objects))]

def test_no_objects():
    columns = ObjectColumns.of([])
    assert columns.kinds == [] and columns.casts_shadow.shape == (0,)
    assert distinct_by_identity([])[0] == [] and distinct_by_identity([])[1].tolist() == []


@pytest.mark.parametrize("rows", [[0, 0, 1, 1, 0], [2, 1, 0], [0], [1, 1, 1], [0, 1, 0, 1]])
def test_distinct_by_identity_numbers_objects_in_the_order_of_their_first_rows(rows):
    things = [[k] for k in range(3)]  # equal lists, told apart only by identity
    items = [things[k] for k in rows]
    distinct, index = distinct_by_identity(items)
    assert all(distinct[i] is item for i, item in zip(index.tolist(), items))
    assert [next(k for k, t in enumerate(things) if t is d) for d in distinct] == list(
        dict.fromkeys(rows))
