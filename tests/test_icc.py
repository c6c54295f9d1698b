"""ICC profile devices (solver.devices.icc, docs/devices.md "ICC profiles"): real
profiles of Debian packages, bad files, the cache, and an independent check of
each gamut against LittleCMS's own round trip through the profile."""
import numpy as np
import pytest

from solver import colorimetry, devices
from solver.devices import icc
from solver.devices.icc import IccProfileError
from tests.icc_profiles import RGB_PROFILES, profile_path

DEVICE_PROFILES = ["default_cmyk", "Gray"] + RGB_PROFILES


@pytest.mark.parametrize("name, kind, space", [("default_cmyk", "printer", "CMYK"),
                                               ("sRGB", "display", "RGB"),
                                               ("Gray", "display", "GRAY")])
def test_profile_kind_and_space(name, kind, space):
    device = devices.from_icc(profile_path(name))
    assert (device.kind, device.profile_space) == (kind, space)
    assert device.name == profile_path(name).name


@pytest.mark.parametrize("name", DEVICE_PROFILES)
def test_scene_white_is_the_device_white_and_inside(name):
    device = devices.from_icc(profile_path(name))
    white = device.to_device([1.0, 1.0, 1.0])
    np.testing.assert_allclose(white, colorimetry.D50_XYZ, atol=1e-12)
    assert device.contains(white)


@pytest.mark.parametrize("name", DEVICE_PROFILES)
def test_scene_black_maps_inside_with_bpc(name):
    device = devices.from_icc(profile_path(name), bpc=True)
    assert device.delta_e(device.to_device([0.0, 0.0, 0.0])) == 0.0


def test_srgb_profile_holds_the_srgb_cube():
    device = devices.from_icc(profile_path("sRGB"))
    x = device.to_device(np.random.default_rng(0).random((20000, 3)))
    assert device.delta_e(x).max() < 0.05


def test_cmyk_black_point_is_littlecms_s():
    device = devices.from_icc(profile_path("default_cmyk"))
    assert device.black_point == pytest.approx(0.0220, abs=5e-4)  # docs/devices.md


def test_the_gamut_is_cached_per_file(tmp_path, monkeypatch):
    monkeypatch.setenv("DDRC_CACHE_DIR", str(tmp_path))
    first = devices.from_icc(profile_path("AdobeRGB"))
    cached = sorted(tmp_path.glob("*.npz"))
    assert len(cached) == 1
    with np.load(cached[0], allow_pickle=False) as data:
        assert set(data.files) == {"samples", "black_point", "white", "grid_steps"}
    second = devices.from_icc(profile_path("AdobeRGB"))
    np.testing.assert_array_equal(first.polytope.vertices, second.polytope.vertices)


def test_a_damaged_cache_file_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("DDRC_CACHE_DIR", str(tmp_path))
    devices.from_icc(profile_path("AdobeRGB"))
    cached, = tmp_path.glob("*.npz")
    cached.write_bytes(b"not a zip")
    assert devices.from_icc(profile_path("AdobeRGB")).contains([0.5, 0.5, 0.4])


def truncated(tmp_path):
    data = profile_path("sRGB").read_bytes()
    path = tmp_path / "truncated.icc"
    path.write_bytes(data[: len(data) // 2])
    return path


def garbage(tmp_path):
    path = tmp_path / "garbage.icc"
    path.write_bytes(np.random.default_rng(0).integers(0, 256, 4000, dtype=np.uint8).tobytes())
    return path


def empty(tmp_path):
    path = tmp_path / "empty.icc"
    path.write_bytes(b"")
    return path


def missing(tmp_path):
    return tmp_path / "missing.icc"


def abstract(tmp_path):
    return profile_path("ITULab")


BAD_FILES = [(truncated, "is truncated"), (garbage, "is not an ICC profile"),
             (empty, "is not an ICC profile"), (missing, "cannot read ICC profile"),
             (abstract, "class 'spac', not an output")]


@pytest.mark.parametrize("make, message", BAD_FILES, ids=[m.__name__ for m, _ in BAD_FILES])
def test_bad_profiles_are_a_clear_value_error(tmp_path, make, message):
    with pytest.raises(IccProfileError, match=message):
        devices.from_icc(make(tmp_path))


def test_only_relative_colorimetric_is_offered():
    with pytest.raises(IccProfileError, match="relative colorimetric"):
        devices.from_icc(profile_path("sRGB"), intent="perceptual")


# -- the independent check: LittleCMS's round trip through the profile -----------

def round_trip_delta_e(path, Lab):
    """CIEDE2000 of Lab colours (D50) against their round trip Lab -> device -> Lab
    through the profile's own tables (BToA then AToB), relative colorimetric, by
    LittleCMS in doubles, the device values clipped to their range between: about
    0 in gamut, at least the distance to the gamut outside."""
    from solver.devices import lcms
    lib, profile = lcms.library(), lcms.Profile(path.read_bytes())
    space = device_space(path)
    lab = lib.cmsCreateLab4Profile(None)
    try:
        device = transform(lib, lab, "Lab", profile.handle, space, Lab, lcms._CHANNELS[space])
        # a float transform of a matrix profile does not clip; the device does
        device = np.clip(device, 0.0, 100.0 if space == "CMYK" else 1.0)
        back = transform(lib, profile.handle, space, lab, "Lab", device, 3)
    finally:
        lib.cmsCloseProfile(lab)
    return colorimetry.delta_E_2000(back, Lab)


def device_space(path):
    return devices.from_icc(path).profile_space


def transform(lib, source, source_space, target, target_space, values, channels):
    from solver.devices import lcms
    handle = lib.cmsCreateTransform(source, lcms.double_type(source_space), target,
                                    lcms.double_type(target_space), lcms.INTENTS["relative"], 0)
    values = np.ascontiguousarray(values, dtype=np.float64)
    out = np.empty((len(values), channels))
    lib.cmsDoTransform(handle, values.ctypes.data, out.ctypes.data, len(values))
    lib.cmsDeleteTransform(handle)
    return out


def depth_inside(device, x):
    """ΔE00 from each colour inside the gamut to its nearest facet (CIEDE2000's local
    quadratic form, ``solver.metric``); 0 outside."""
    from solver.metric import device_metric
    hull = device.polytope
    inside = hull.contains(x)
    inverse = np.linalg.inv(device_metric(device, x[inside]))
    reach = np.sqrt(np.einsum("fi,nij,fj->nf", hull.normals, inverse, hull.normals))
    depth = np.zeros(len(x))
    depth[inside] = ((hull.offsets - x[inside] @ hull.normals.T) / reach).min(axis=1)
    return depth


def random_lab(count=20000):
    rng = np.random.default_rng(1)
    return np.column_stack([rng.uniform(5, 98, count), rng.uniform(-110, 110, (count, 2))])


#: (profile, share of colours 0.5 ΔE00 inside that round-trip within 0.5 ΔE00, and
#: within 1.5): the CMYK profile's BToA tables invert its AToB only to about a
#: ΔE00 (docs/devices.md, "ICC profiles").
INSIDE_AGREEMENT = [("default_cmyk", 0.55, 0.90), ("sRGB", 0.99, 0.999),
                    ("AdobeRGB", 0.99, 0.999), ("LStar-RGB", 0.99, 0.999)]


@pytest.mark.parametrize("name, within_half, within_one_and_half", INSIDE_AGREEMENT)
def test_colours_deep_inside_survive_littlecms_round_trip(name, within_half,
                                                          within_one_and_half):
    path = profile_path(name)
    Lab = random_lab()
    deep = depth_inside(devices.from_icc(path),
                        colorimetry.Lab_to_XYZ(Lab, colorimetry.D50_XYZ)) > 0.5
    trip = round_trip_delta_e(path, Lab[deep])
    assert deep.sum() > 1000
    assert (trip < 0.5).mean() > within_half
    assert (trip < 1.5).mean() > within_one_and_half


@pytest.mark.parametrize("name", ["default_cmyk"] + RGB_PROFILES)
def test_colours_far_outside_fail_littlecms_round_trip(name):
    path = profile_path(name)
    Lab = random_lab()
    far = devices.from_icc(path).delta_e(colorimetry.Lab_to_XYZ(Lab, colorimetry.D50_XYZ)) > 0.5
    trip = round_trip_delta_e(path, Lab[far])
    assert far.sum() > 1000
    assert (trip > 0.5).mean() > 0.99


# -- the simplified hull (solver.gamut.simplify_inside, docs/devices.md "ICC profiles") --

#: (profile, facets of the sampled hull, of the simplified one)
SIMPLIFIED_FACETS = [("default_cmyk", 996, 204), ("sRGB", 180, 11), ("AdobeRGB", 120, 10),
                     ("LStar-RGB", 120, 10), ("Gray", 6, 6)]


@pytest.mark.parametrize("name, sampled, simplified", SIMPLIFIED_FACETS)
def test_the_gamut_is_the_sampled_hull_simplified_inside_it(name, sampled, simplified):
    device = devices.from_icc(profile_path(name))
    full, inner = device.sampled_polytope, device.polytope
    assert (len(full.normals), len(inner.normals)) == (sampled, simplified)
    vertices = {tuple(v) for v in full.vertices}
    assert all(tuple(v) in vertices for v in inner.vertices)  # so inner lies inside full
    error = icc._d50_delta_e(full.vertices, inner.project(full.vertices))
    assert error.max() == pytest.approx(device.simplification_de)
    assert device.simplification_de <= icc.SIMPLIFY_DE


def surface_points(polytope, per_triangle, seed=0):
    """Random points on every triangle of ``polytope``'s boundary."""
    triangles = np.concatenate(polytope._facet_triangles)
    weights = np.random.default_rng(seed).dirichlet([1, 1, 1], size=(len(triangles), per_triangle))
    return np.einsum("tkc,tcj->tkj", weights, polytope.vertices[triangles]).reshape(-1, 3)


def test_the_sampled_surface_is_near_the_simplified_one():
    """ΔE00 is not convex in XYZ: between the vertices (<= 0.1) the sampled surface
    lies up to 0.12 ΔE00 from the simplified hull (docs/devices.md)."""
    device = devices.from_icc(profile_path("default_cmyk"))
    points = surface_points(device.sampled_polytope, 20)
    error = icc._d50_delta_e(points, device.polytope.project(points))
    assert 0.1 < error.max() < 0.125
    assert np.median(error) < 0.03


def test_projection_onto_the_simplified_gamut_is_inside_and_near_the_sampled_one_s():
    """sRGB-cube colours: projected inside both hulls; their ΔE00 to the gamut at most
    0.22 more than to the sampled hull; in XYZ never nearer and no farther than
    the Hausdorff distance (the farthest sampled vertex), as convexity guarantees."""
    device = devices.from_icc(profile_path("default_cmyk"))
    full, inner = device.sampled_polytope, device.polytope
    x = device.to_device(np.random.default_rng(6).random((50000, 3)))
    projected, nearest = device.project(x), full.project(x)
    assert full.contains(projected).all() and inner.contains(projected).all()
    excess = icc._d50_delta_e(x, projected) - icc._d50_delta_e(x, nearest)
    assert excess.max() < 0.22  # (ΔE00 is not the Euclidean distance: some are less)
    hausdorff = np.linalg.norm(full.vertices - inner.project(full.vertices), axis=1).max()
    reach = np.linalg.norm(x - projected, axis=1) - np.linalg.norm(x - nearest, axis=1)
    assert reach.min() >= -1e-12  # the gamut is inside the sampled hull: never nearer
    assert reach.max() <= hausdorff + 1e-12
