"""seed() and rand() give POV-Ray 3.7's own sequence (issue 20), so that scenes
which place objects with them come out where POV-Ray puts them.

The sequences below are what POV-Ray 3.7.0.10 printed for the scenes built here:
with the scene written to scene.pov,

    povray +Iscene.pov -D +W1 +H1 +O/dev/null 2>&1 | grep -E '^(rand|centre) '

(#debug goes to the console; one value a line, as the console wraps long lines).
The tests marked povray run the binary again and compare.
"""
from __future__ import annotations

import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

import ddrlang
from ddrlang import errors
from ddrlang.functions import RandomStream
from renderer.povray import povray_executable

HEAD = ("#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n"
        "camera { location <0, 2, -8> look_at <0, 1, 0> }\n"
        "light_source { <3, 9, -7> color rgb 1 }\n")

#: Whole, negative and fractional seeds, the largest C int and one past C's ints.
SEEDS = [0, 1, 42, 12345, -1, -42, 2.7, -3.9, 2147483647, 4294967295]
CALLS = 20


def sequence_scene() -> str:
    """CALLS values of rand for each seed, one #debug line each."""
    parts = [HEAD]
    for seed in SEEDS:
        parts.append(f"#declare R = seed({seed});\n#declare J = 0;\n#while (J < {CALLS})\n"
                     f'  #debug concat("rand {seed} ", str(rand(R), 0, 16), "\\n")\n'
                     "  #declare J = J + 1;\n#end\n")
    parts.append("sphere { 0, 1 pigment { rgb 1 } }\n")
    return "".join(parts)


X, Y, Z = "rand(R) * 10 - 5", "pow(rand(R), 2) * 3", "4 + 2 * rand(R)"


def sphere_scene(debug: bool) -> str:
    """Spheres placed with rand in a #while loop; with ``debug``, the same
    expressions printed instead, in the same order, so the stream runs alike."""
    place = (f'#debug concat("centre ", str({X}, 0, 16), " ", str({Y}, 0, 16), " ", '
             f'str({Z}, 0, 16), "\\n")' if debug
             else f"sphere {{ <{X}, {Y}, {Z}>, 0.3 pigment {{ rgb 1 }} }}")
    return (HEAD + "#declare R = seed(2024);\n#declare I = 0;\n#while (I < 12)\n"
            f"  {place}\n  #declare I = I + 1;\n#end\n"
            + ("sphere { 0, 1 }\n" if debug else ""))


#: POV-Ray's rand values for each seed, as str(rand(R), 0, 16) printed them.
POVRAY_SEQUENCES = {
    0: [
        "0.0000028742942966", "0.4665636845088014", "0.2490702288339544", "0.9658760421364280",
        "0.6365040330301281", "0.8638190820030447", "0.4337318882890353", "0.0385011565029857",
        "0.3087241838939311", "0.7643721808596450", "0.9355960711686863", "0.3674722733831667",
        "0.6800913954340134", "0.8767894084744131", "0.4272327673219221", "0.0851782225270705",
        "0.9035547622254945", "0.5827061921783504", "0.1871575543627044", "0.9981449500187638",
    ],
    1: [
        "0.4219928752682155", "0.4871211982069353", "0.6658962156311368", "0.9757319050784530",
        "0.3654815392488338", "0.9379843240459413", "0.2977743969060886", "0.7189604699888640",
        "0.0969344428966135", "0.6259494367116013", "0.5285836673641073", "0.5003449035576416",
        "0.9658100425651786", "0.8189158113251710", "0.5076424834569083", "0.4385859485339806",
        "0.2364570829636550", "0.9709285050562882", "0.4398761439230005", "0.2618394562187231",
    ],
    42: [
        "0.7235829112407711", "0.3299792595975984", "0.7557616703574922", "0.3798222854686487",
        "0.2535592967769036", "0.9787592471062111", "0.7235172516022617", "0.6177923163906187",
        "0.4135550641020656", "0.9506169280387966", "0.8410751153344929", "0.9481227395469608",
        "0.6802745721489830", "0.4460983286719067", "0.8044408442928551", "0.9283027115576674",
        "0.8854522397474973", "0.8880433293264460", "0.8013383135668324", "0.0733142174019744",
    ],
    12345: [
        "0.4665636845088014", "0.2490702288339544", "0.9658760421364280", "0.6365040330301281",
        "0.8638190820030447", "0.4337318882890353", "0.0385011565029857", "0.3087241838939311",
        "0.7643721808596450", "0.9355960711686863", "0.3674722733831667", "0.6800913954340134",
        "0.8767894084744131", "0.4272327673219221", "0.0851782225270705", "0.9035547622254945",
        "0.5827061921783504", "0.1871575543627044", "0.9981449500187638", "0.3068261047142619",
    ],
    -1: [
        "0.5780128735532083", "0.4460061708106673", "0.8322442422696027", "0.9560201791944030",
        "0.9075265268114224", "0.7896538399601480", "0.5696893796719819", "0.3580418432499379",
        "0.5205139248912488", "0.9027949250076885", "0.3426084747404345", "0.2345996432086918",
        "0.3943727483028482", "0.9346630056236551", "0.3468230511869357", "0.7317704967529910",
        "0.5706524412545032", "0.1944838793004127", "0.9344389650352390", "0.7344504435859738",
    ],
    -42: [
        "0.2764228375806526", "0.6031481094200043", "0.7423787875432472", "0.5519297985713766",
        "0.0194487690505220", "0.7488789168998783", "0.1439465249758089", "0.4592099968481832",
        "0.2038933036857968", "0.5781274336804932", "0.0301170267700490", "0.7868218074522032",
        "0.6799082187190438", "0.3074804880440888", "0.0500246903509890", "0.2420537337293042",
        "0.9216572847034915", "0.2773690550302549", "0.5729767953914070", "0.9229756824027224",
    ],
    2.7: [
        "0.8439828762421344", "0.5076787119050693", "0.0827222021954884", "0.9855877680204780",
        "0.0944590454675395", "0.0121495658560073", "0.1618169055231421", "0.3994197832419117",
        "0.8851447021321265", "0.4875266925635577", "0.1215712635595285", "0.6332175337321165",
        "0.2515286894635131", "0.7610422141759289", "0.5880521995918947", "0.7919936745408908",
        "0.5693594039346462", "0.3591508177013953", "0.6925947334832965", "0.5255339626515131",
    ],
    -3.9: [
        "0.7340328718382011", "0.4048911434143994", "0.9985922689080686", "0.9363084533103528",
        "0.4495715141411805", "0.6413233558743549", "0.8416043624378751", "0.9971232167438425",
        "0.9440934068858841", "0.1796404130709452", "0.1566332821167617", "0.9688543830925725",
        "0.8229354542733486", "0.0504101996893087", "0.1860036189169631", "0.0249550447391707",
        "0.9048477995453513", "0.4180392537773678", "0.4290017859146469", "0.2070614307203939",
    ],
    2147483647: [
        "0.0780128734367930", "0.9460061709270827", "0.3322442421531873", "0.4560201790779876",
        "0.4075265266950071", "0.2896538398437327", "0.0696893795555666", "0.8580418433663533",
        "0.0205139247748335", "0.4027949248912732", "0.8426084748568499", "0.7345996433251071",
        "0.8943727484192636", "0.4346630055072399", "0.8468230513033511", "0.2317704966365757",
        "0.0706524411380879", "0.6944838794168280", "0.4344389649188237", "0.2344504434695585",
    ],
    4294967295: [
        "0.5000028744107119", "0.9665636846252167", "0.7490702289503697", "0.4658760420200126",
        "0.1365040329137128", "0.3638190818866294", "0.9337318884054506", "0.5385011566194010",
        "0.8087241840103465", "0.2643721807432296", "0.4355960710522709", "0.8674722734995820",
        "0.1800913953175981", "0.3767894083579977", "0.9272327674383374", "0.5851782226434858",
        "0.4035547621090791", "0.0827061920619351", "0.6871575544791197", "0.4981449499023484",
    ],
}

#: The sphere centres POV-Ray printed for sphere_scene(debug=True).
POVRAY_CENTRES = [
    (-3.9223535333113637, 0.0168621323428241, 5.8097346201096043),
    (4.1414263213848290, 0.0226948637030678, 5.9485378838024427),
    (-2.4423060676647128, 0.2490935692123450, 5.2925770104146972),
    (0.9673809041193167, 0.0609110230291411, 4.6033513677779938),
    (4.7463305433621468, 1.6455930832739174, 4.3529963731656309),
    (-1.1758450596071417, 1.4609932909350478, 4.6893345482389757),
    (1.8958270542546707, 1.5372199239191451, 5.4364704926117486),
    (0.7832690574655468, 2.0947183456264229, 5.8865965087634038),
    (-1.5981012365310687, 0.0199332989135112, 4.0661429572073144),
    (0.3319338255869075, 1.0941648318407502, 4.9260776501442489),
    (2.9537337361727225, 0.9377794932998313, 5.9979936042795874),
    (-0.8274011350766290, 0.1810179377010663, 5.7393948160436459),
]


def debug_lines(sc, prefix: str) -> list[str]:
    """The text of ddrc's #debug notes that start with ``prefix``."""
    texts = [note.split(": debug: ", 1)[1] for note in sc.warnings if ": debug: " in note]
    return [text for text in texts if text.startswith(prefix)]


def povray_debug_lines(text: str, prefix: str) -> list[str]:
    """The #debug lines starting with ``prefix`` that povray prints for scene ``text``."""
    with tempfile.TemporaryDirectory(prefix="ddrc-rand-") as tmp:
        conf = Path(tmp) / ".povray" / "3.7"
        conf.mkdir(parents=True)
        (conf / "povray.conf").write_text("")
        (Path(tmp) / "scene.pov").write_text(text, encoding="utf-8")
        proc = subprocess.run([povray_executable(), "+Iscene.pov", "-D", "+W1", "+H1",
                               "+O/dev/null"], cwd=tmp, env=dict(os.environ, HOME=tmp),
                              capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return [line for line in (proc.stdout + proc.stderr).splitlines() if line.startswith(prefix)]


def stored_sequence_lines() -> list[str]:
    return [f"rand {seed} {value}" for seed in SEEDS for value in POVRAY_SEQUENCES[seed]]


def ddrc_centres(sc) -> list[tuple[float, float, float]]:
    return [tuple(obj.transform[:3, :3] @ obj.shape["center"] + obj.transform[:3, 3])
            for obj in sc.objects if obj.shape.kind == "sphere"]


@pytest.mark.parametrize("seed", SEEDS)
def test_a_stream_gives_povrays_sequence(seed):
    stream = RandomStream(float(seed))
    assert [f"{stream.next():.16f}" for _ in range(CALLS)] == POVRAY_SEQUENCES[seed]


def test_the_scene_language_prints_povrays_sequences():
    assert debug_lines(ddrlang.parse(sequence_scene()), "rand ") == stored_sequence_lines()


def test_spheres_placed_with_rand_sit_where_povray_puts_them():
    np.testing.assert_allclose(ddrc_centres(ddrlang.parse(sphere_scene(debug=False))),
                               POVRAY_CENTRES, rtol=0, atol=1e-12)


def test_a_stream_is_advanced_wherever_it_is_bound():
    sc = ddrlang.parse(HEAD + "#declare R = seed(1);\n#declare S = R;\n"
                       "#declare A = rand(R);\n#declare B = rand(R);\n#declare C = rand(S);\n"
                       "sphere { <A, B, C>, 0.1 }")
    first_three = [float(v) for v in POVRAY_SEQUENCES[1][:3]]
    np.testing.assert_allclose(ddrc_centres(sc), [first_three], rtol=0, atol=1e-15)


def test_values_stay_in_the_unit_interval():
    stream = RandomStream(0.0)
    values = [stream.next() for _ in range(10000)]
    assert 0.0 <= min(values) and max(values) <= 1.0


@pytest.mark.parametrize("body, kind, column, message", [
    ("#declare A = rand(1);", errors.DdrTypeError, 14,
     "rand needs a random stream from seed(), not a float"),
    ('#declare R = seed("one");', errors.DdrTypeError, 14, "seed needs a float, not a string"),
    ("#declare A = rand();", errors.DdrTypeError, 14, "rand does not take 0 argument(s)"),
    ("#declare R = seed(1);\n#declare A = R * 2;", errors.DdrTypeError, 14,
     "cannot do arithmetic with a random stream"),
    ("#declare R = seed(1)\nsphere { 0, 1 }", errors.DdrSyntaxError, 1, "missing ';'"),
])
def test_a_wrong_argument_is_reported_at_the_call(body, kind, column, message):
    with pytest.raises(kind) as caught:
        ddrlang.parse(HEAD + body)
    first_line = str(caught.value).splitlines()[0]
    assert message in first_line and first_line.split(":")[2] == str(column)


@pytest.mark.povray
def test_povray_prints_the_stored_sequences():
    assert povray_debug_lines(sequence_scene(), "rand ") == stored_sequence_lines()


@pytest.mark.povray
def test_povray_prints_the_centres_ddrc_places():
    printed = [tuple(float(v) for v in line.split()[1:])
               for line in povray_debug_lines(sphere_scene(debug=True), "centre ")]
    assert len(printed) == 12
    np.testing.assert_allclose(ddrc_centres(ddrlang.parse(sphere_scene(debug=False))),
                               printed, rtol=0, atol=1e-12)
