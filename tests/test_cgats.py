"""solver.cgats: the CGATS reader (keywords, DATA_FORMAT, DATA) on small texts
and on the FOGRA39L data the printer is built from."""
from importlib import resources

import numpy as np
import pytest

from solver.cgats import CgatsError, read_cgats

SMALL = """CTI3

KEYWORD "DEVICE_CLASS"
DEVICE_CLASS "OUTPUT"
ORIGINATOR "Fogra, www.fogra.org"
NUMBER_OF_FIELDS 3
# a comment line
BEGIN_DATA_FORMAT
SAMPLE_ID CMYK_C LAB_L
END_DATA_FORMAT
NUMBER_OF_SETS 2
BEGIN_DATA
1 0 95.00
2 100 55.00
END_DATA
"""


def test_file_type_is_the_first_line():
    assert read_cgats(SMALL)[0].file_type == "CTI3"


def test_keywords_lose_their_quotes():
    keywords = read_cgats(SMALL)[0].keywords
    assert keywords["DEVICE_CLASS"] == "OUTPUT"
    assert keywords["ORIGINATOR"] == "Fogra, www.fogra.org"
    assert "KEYWORD" not in keywords


def test_data_format_names_the_fields():
    assert read_cgats(SMALL)[0].fields == ("SAMPLE_ID", "CMYK_C", "LAB_L")


def test_columns_are_numbers_in_row_order():
    table = read_cgats(SMALL)[0]
    np.testing.assert_array_equal(table.columns(["CMYK_C", "LAB_L"]), [[0, 95], [100, 55]])


def test_several_tables_are_read_in_order():
    tables = read_cgats(SMALL + SMALL.split("\n", 1)[1].replace("95.00", "90.00"))
    assert [t.column("LAB_L")[0] for t in tables] == [95.0, 90.0]


BROKEN = [
    ("", "empty CGATS file"),
    (SMALL.replace("2 100 55.00", "2 100"), "2 values for 3 fields"),
    (SMALL.replace("NUMBER_OF_SETS 2", "NUMBER_OF_SETS 3"), "NUMBER_OF_SETS 3 but 2 rows"),
    (SMALL.replace("END_DATA\n", ""), "unclosed DATA section"),
    (SMALL.split("BEGIN_DATA_FORMAT")[0], "no DATA section"),
    ("CTI3\nBEGIN_DATA\n1\nEND_DATA\n", "BEGIN_DATA before any DATA_FORMAT"),
    ('CTI3\nORIGINATOR "unclosed\n', "No closing quotation"),
]


@pytest.mark.parametrize("text, message", BROKEN)
def test_broken_text_is_a_clear_error(text, message):
    with pytest.raises(CgatsError, match=message):
        read_cgats(text)


@pytest.mark.parametrize("field, message", [("XYZ_X", "no field 'XYZ_X'"),
                                            ("SAMPLE_ID", None)])
def test_a_missing_field_is_a_clear_error(field, message):
    table = read_cgats(SMALL)[0]
    if message is None:
        assert table.column(field).tolist() == [1.0, 2.0]
    else:
        with pytest.raises(CgatsError, match=message):
            table.column(field)


def test_the_fogra39l_data_has_1617_patches_of_eleven_fields():
    text = resources.files("solver.data").joinpath("fogra39l_1617.ti3").read_text()
    table, = read_cgats(text)
    assert len(table.rows) == 1617
    assert table.fields == ("SAMPLE_ID", "CMYK_C", "CMYK_M", "CMYK_Y", "CMYK_K", "XYZ_X",
                            "XYZ_Y", "XYZ_Z", "LAB_L", "LAB_A", "LAB_B")
    assert table.keywords["DESCRIPTOR"] == "FOGRA39L"
