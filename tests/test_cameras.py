"""POV-Ray's cameras (renderer.camera, ddrlang.camera) agree with POV-Ray 3.7.

One scene (tests/scenes/cameras/room.pov, things on every side) is seen by each
camera kind, with ``angle``, ``up``/``right``, ``sky`` and the camera's transforms;
POV-Ray renders it at 160x120 and ``evaluate()`` must agree on at least 99.9% of the
pixels (2e-3 relative + 1e-4 absolute).
"""
from pathlib import Path

import numpy as np
import pytest

import ddrlang
from renderer import render
from renderer.povray import render_povray

ROOT = Path(__file__).resolve().parent.parent
ROOM = ROOT / "tests" / "scenes" / "cameras" / "room.pov"
WIDTH, HEIGHT = 160, 120
CAMERA = "camera { location <0, 2, -6> look_at <0, 1, 0> }"

#: the camera blocks, each replacing the scene's own
CAMERAS = [
    "camera { orthographic location <0, 2, -6> look_at <0, 1, 0> }",
    "camera { orthographic location <0, 2, -6> look_at <0, 1, 0> angle 40 }",
    "camera { orthographic location <0, 2, -6> look_at <0, 1, 0> up y*3 right x*4 }",
    "camera { orthographic location <0, 2, -6> look_at <0, 1, 0> rotate <10, 20, 0> }",
    "camera { fisheye location <0, 2, -6> look_at <0, 1, 0> angle 180 }",
    "camera { fisheye location <0, 2, -6> look_at <0, 1, 0> angle 120 }",
    "camera { ultra_wide_angle location <0, 2, -6> look_at <0, 1, 0> angle 150 }",
    "camera { omnimax location <0, 2, -6> look_at <0, 1, 0> }",
    "camera { panoramic location <0, 2, -6> look_at <0, 1, 0> }",
    "camera { cylinder 1 location <0, 2, -6> look_at <0, 1, 0> angle 120 }",
    "camera { cylinder 2 location <0, 2, -6> look_at <0, 1, 0> angle 100 }",
    "camera { cylinder 3 location <0, 2, -6> look_at <0, 1, 0> angle 120 }",
    "camera { cylinder 4 location <0, 2, -6> look_at <0, 1, 0> angle 100 }",
    "camera { spherical location <0, 2, -6> look_at <0, 1, 0> }",
    "camera { spherical location <0, 2, -6> look_at <0, 1, 0> angle 180 }",
    "camera { spherical location <0, 2, -6> look_at <0, 1, 0> angle 200, 90 }",
    "camera { perspective location <0, 2, -6> look_at <0, 1, 0> rotate y*20 translate x*0.5 }",
    "camera { location <0, 0, -6> look_at <0, 0, 0> sky <0.3, 1, 0> scale <1, 2, 1> }",
    "camera { orthographic location 6*y look_at 0 }",  # along sky: the given right holds
    "camera { location <0, 9, 0> look_at 0 right -x*1.33 }",
]


#: A mesh camera's meshes, one face per pixel in POV-Ray's order (row by row from the
#: top): a perspective fan (a face's normal is its ray, ``V x U``: Compute_Mesh_Triangle)
#: and a flat grid; ``Rows`` rows of them (fewer than the image's: pixels without a face).
MESHES = """#macro Faces(Rows, Fanned)
  mesh { #local J = 0; #while (J < Rows) #local I = 0; #while (I < image_width)
    #local X0 = (I + 0.5) / image_width - 0.5; #local Y0 = 0.5 - (J + 0.5) / image_height;
    #local D = (Fanned ? vnormalize(<X0 * 1.33, Y0, 1>) : -z);
    #local U = vnormalize(vcross(y, D)) * 0.01; #local V = vcross(U, D);
    #local P = <X0 * 4, Y0 * 3, 0>;
    triangle { P, P + U, P + V }
    #local I = I + 1; #end #local J = J + 1; #end }
#end
#declare Fan = Faces(image_height, true)
#declare Half = Faces(image_height / 2, false)
"""

#: mesh cameras (distribution 0): one mesh moved and turned, with ``location.z``
#: moving each ray's start along its face's normal; two meshes averaged where both
#: have the pixel's face, the second's rays reversed by ``direction -z``
MESH_CAMERAS = [
    MESHES + "camera { mesh_camera { 1 0 mesh { Fan scale 0.1 rotate x*10 "
             "translate <0, 2, -6> } } location <0, 0, 0.5> }",
    MESHES + "camera { mesh_camera { 2 0 mesh { Fan translate <0, 1.5, -6> } "
             "mesh { Half rotate y*180 translate <0, 1, 5> } } direction -z }",
]


def _text(camera: str) -> str:
    text = ROOM.read_text()
    assert CAMERA in text
    return text.replace(CAMERA, camera)


@pytest.mark.povray
@pytest.mark.parametrize("camera", CAMERAS + MESH_CAMERAS)
def test_camera_matches_povray(camera):
    text = _text(camera)
    image = render(ddrlang.parse(text, str(ROOM), WIDTH, HEIGHT)).evaluate()
    reference = render_povray(text, WIDTH, HEIGHT).image
    bad = (np.abs(image - reference) > 2e-3 * np.abs(reference) + 1e-4).any(axis=2)
    assert bad.mean() <= 0.001, f"{int(bad.sum())} pixels differ: {np.argwhere(bad)[:8]}"


def test_each_camera_gives_its_own_picture():
    """The kinds differ from each other and from the scene's perspective camera."""
    pictures = [render(ddrlang.parse(_text(c), str(ROOM), 40, 30)).evaluate()
                for c in [CAMERA] + CAMERAS + MESH_CAMERAS]
    for k, picture in enumerate(pictures):
        for other in pictures[:k]:
            assert np.abs(picture - other).max() > 0.05


def test_a_fisheye_traces_no_ray_outside_its_circle():
    stats: dict = {}
    scene = ddrlang.parse(_text(CAMERAS[4]), str(ROOM), 40, 30)
    image = render(scene, stats=stats).evaluate()
    assert stats["camera_rays"] < 40 * 30 and not image[0, 0].any()


@pytest.mark.parametrize("camera,message", [
    ("camera { cylinder 5 }", "a cylinder camera is of type 1, 2, 3 or 4, not 5"),
    ("camera { orthographic angle 200 }", "angle must be from 0 to below 180 degrees"),
    ("camera { fisheye angle -5 }", "must not be negative"),
    ("camera { angle 60, 30 }", "only a spherical camera has two angles"),
    ("camera { mesh_camera { 0 0 mesh { triangle { 0, x, y } } } }",
     "rays per pixel may not be 0"),
    ("camera { mesh_camera { 2 0 mesh { triangle { 0, x, y } } } }",
     "rays per pixel must be at most the number of meshes"),
    ("camera { mesh_camera { 1 4 mesh { triangle { 0, x, y } } } }", "distribution is 0, 1, 2"),
    ("camera { mesh_camera { 1 0 mesh { triangle { 0, x, y } } smooth } }",
     "smooth can only be used with distribution method #3"),
])
def test_bad_cameras_are_located_errors(camera, message):
    with pytest.raises(ddrlang.DdrError, match=message) as info:
        ddrlang.parse(f"sphere {{ 0, 1 }}\n{camera}")
    assert info.value.line == 2


def test_a_mesh_camera_s_other_distributions_are_named():
    scene = ddrlang.parse("sphere { 0, 1 }\ncamera { mesh_camera { 1 1 mesh { triangle { 0, x, y } "
                          "} } }")
    assert [f.name for f in scene.features] == ["mesh_camera distribution 1"]


def test_a_camera_looking_along_its_sky_warns_as_povray_does():
    scene = ddrlang.parse(f"sphere {{ 0, 1 }}\ncamera {{ location 6*y look_at 0 }}")
    assert any("looks straight along its sky vector" in w and ":2:" in w for w in scene.warnings)
