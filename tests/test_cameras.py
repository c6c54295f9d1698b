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


def _text(camera: str) -> str:
    text = ROOM.read_text()
    assert CAMERA in text
    return text.replace(CAMERA, camera)


@pytest.mark.povray
@pytest.mark.parametrize("camera", CAMERAS)
def test_camera_matches_povray(camera):
    text = _text(camera)
    image = render(ddrlang.parse(text, str(ROOM), WIDTH, HEIGHT)).evaluate()
    reference = render_povray(text, WIDTH, HEIGHT).image
    bad = (np.abs(image - reference) > 2e-3 * np.abs(reference) + 1e-4).any(axis=2)
    assert bad.mean() <= 0.001, f"{int(bad.sum())} pixels differ: {np.argwhere(bad)[:8]}"


def test_each_camera_gives_its_own_picture():
    """The kinds differ from each other and from the scene's perspective camera."""
    pictures = [render(ddrlang.parse(_text(c), str(ROOM), 40, 30)).evaluate()
                for c in [CAMERA] + CAMERAS]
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
])
def test_bad_cameras_are_located_errors(camera, message):
    with pytest.raises(ddrlang.DdrError, match=message) as info:
        ddrlang.parse(f"sphere {{ 0, 1 }}\n{camera}")
    assert info.value.line == 2


def test_a_camera_looking_along_its_sky_warns_as_povray_does():
    scene = ddrlang.parse(f"sphere {{ 0, 1 }}\ncamera {{ location 6*y look_at 0 }}")
    assert any("looks straight along its sky vector" in w and ":2:" in w for w in scene.warnings)
