"""renderer.images: linear EXR keeps the data, PNG is a clipped sRGB display copy."""
import numpy as np
import pytest

from renderer.images import (CHROMATICITIES, ImageWriteError, colorspace_for, linear_to_srgb,
                             write_exr, write_png)


def read(path, pixel_type):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(str(path))
    spec = inp.spec()
    pixels = inp.read_image(0, 0, 0, 3, pixel_type)
    inp.close()
    return pixels, spec


@pytest.fixture
def picture():
    rng = np.random.default_rng(5)
    image = rng.uniform(-0.2, 2.0, (6, 8, 3))
    image[0, 0] = [40.0, -3.0, 1e-3]
    return image


def test_exr_keeps_unclamped_linear_values(tmp_path, picture):
    write_exr(tmp_path / "a.exr", picture)
    pixels, spec = read(tmp_path / "a.exr", "float")
    assert spec.format == "float"
    np.testing.assert_allclose(pixels, picture, rtol=1e-7, atol=1e-12)


@pytest.mark.parametrize("working_space,colorspace",
                         [("srgb", "lin_rec709"), ("p3", "lin_p3d65"), ("adobergb", "lin_adobergb"),
                          ("rec2020", "lin_rec2020"), ("crt", "lin_smptec")])
def test_exr_names_its_colour_space(tmp_path, picture, working_space, colorspace):
    assert colorspace_for(working_space) == colorspace
    write_exr(tmp_path / "a.exr", picture, colorspace=colorspace)
    _, spec = read(tmp_path / "a.exr", "float")
    assert spec.getattribute("ddrc:colorspace") == colorspace
    if colorspace != "lin_smptec":  # OpenImageIO knows no name for SMPTE C
        assert spec.getattribute("oiio:ColorSpace").startswith(colorspace)
    np.testing.assert_allclose(spec.getattribute("chromaticities"), CHROMATICITIES[colorspace],
                               rtol=1e-6)


def test_png_is_clipped_srgb_for_display_only(tmp_path, picture):
    before = picture.copy()
    write_png(tmp_path / "a.png", picture)
    pixels, spec = read(tmp_path / "a.png", "uint8")
    np.testing.assert_array_equal(picture, before)  # the data is never clipped
    assert spec.format == "uint8" and "srgb" in spec.getattribute("oiio:ColorSpace").lower()
    assert pixels[0, 0].tolist() == [255, 0, 3]
    expected = np.round(linear_to_srgb(np.clip(picture, 0, 1)) * 255)
    np.testing.assert_array_equal(pixels, expected)


@pytest.mark.parametrize("linear,encoded", [(0.0, 0.0), (0.0031308, 0.040449936), (0.5, 0.735356983),
                                            (1.0, 1.0)])
def test_srgb_transfer_function(linear, encoded):
    assert linear_to_srgb(np.array(linear)) == pytest.approx(encoded, abs=1e-8)


def test_bad_images_are_refused_with_a_message(tmp_path):
    with pytest.raises(ImageWriteError, match="height, width, 3"):
        write_png(tmp_path / "a.png", np.zeros((4, 4)))
    with pytest.raises(ImageWriteError, match="NaN or inf"):
        write_exr(tmp_path / "a.exr", np.full((2, 2, 3), np.nan))
    with pytest.raises(ImageWriteError, match="cannot write"):
        write_exr(tmp_path / "missing" / "dir" / "a.exr", np.zeros((2, 2, 3)))
    with pytest.raises(ValueError, match="unknown working space"):
        colorspace_for("cmyk")


@pytest.mark.parametrize("alias,colorspace", [("srgb", "lin_rec709"), ("p3", "lin_p3d65"),
                                              ("crt", "lin_smptec"), ("lin_rec709", "lin_rec709")])
def test_working_space_spellings_name_the_same_colour_space(tmp_path, picture, alias, colorspace):
    write_exr(tmp_path / "a.exr", picture, colorspace=alias)
    _, spec = read(tmp_path / "a.exr", "float")
    assert spec.getattribute("ddrc:colorspace") == colorspace
