"""The docs and the code's comments name only files the repository has.

A newcomer follows the links of README.md and docs/*.md, and the file names
that docstrings and comments cite ("see docs/solver.md"); each must resolve to a
file in this repository, not to a design note only the authors have.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
PAGES = [ROOT / "README.md", *sorted(DOCS.glob("*.md"))]
SOURCE_PACKAGES = ["ddrc", "ddrlang", "renderer", "solver", "grammar", "bench"]
SOURCES = sorted(p for package in SOURCE_PACKAGES if (ROOT / package).is_dir()
                 for p in (ROOT / package).rglob("*.py"))

#: A Markdown link or image: [text](target) or ![alt](target).
MARKDOWN_LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
#: A file name with one of the extensions a repository file of ours has (after
#: POV-Ray's ``+I``/``+O`` option prefix, if any).
FILE_NAME = re.compile(
    r"(?<![\w./<>-])(?:\+[IO])?([\w./-]*\w\.(?:md|py|lark|csv|ti3|png|json|ddr|pov|inc))(?![\w-])")
#: Dotted module paths such as ``solver.ddr`` or ``renderer.povray`` are not file names.
MODULE_PATH = re.compile(r"^(?:%s)\.\w+$" % "|".join(SOURCE_PACKAGES + ["tests"]))

#: Names that are not files of this repository, and why.  Keep it short.
NOT_REPOSITORY_FILES = {
    # written by the tool or the benchmark, named as examples of its outputs
    "fixed.pov", "out.ddr", "bad.ddr", "comparison.png", "results.json",
    "error_vs_time_SCENE.png", "report.json", "FILE.json", "before.json",
    # POV-Ray's own files, and the placeholder input of a povray command line
    "colors.inc", "functions.inc", "transforms.inc", "scene.pov", "scene.ddr",
}
#: Folders whose files are made by running something, so are not in git.
GENERATED_FOLDERS = ("bench/results/", "/tmp/", "~/.cache/")
#: Pages whose tables name POV-Ray's own sample scenes and include files (bench/corpus.py
#: writes them), relative to POV-Ray's folders rather than this repository.
POVRAY_CORPUS_PAGES = {"docs/corpus.md"}
POVRAY_FILE = re.compile(r"\.(?:pov|inc)$")


def _is_external(target: str) -> bool:
    return re.match(r"^[a-z][a-z0-9+.-]*:", target) is not None or target.startswith("#")


def markdown_links(page: Path) -> list[str]:
    """The relative link targets of a page, without their #anchors."""
    targets = (m.group(1) for m in MARKDOWN_LINK.finditer(page.read_text(encoding="utf-8")))
    return [t.split("#", 1)[0] for t in targets if not _is_external(t)]


def comment_text(source: Path) -> str:
    """The comments and docstrings of a Python file (string literals that stand alone)."""
    text = source.read_text(encoding="utf-8")
    comments = re.findall(r"#[^\n]*", text)
    docstrings = re.findall(r'"""(.*?)"""', text, flags=re.S)
    return "\n".join(comments + docstrings)


def named_files(text: str) -> set[str]:
    names = set(FILE_NAME.findall(text))
    return {n for n in names if n not in NOT_REPOSITORY_FILES and not MODULE_PATH.match(n)
            and not any(folder in n for folder in GENERATED_FOLDERS) and not n.startswith("~")}


def _repository_file_names() -> set[str]:
    return {p.name for p in ROOT.rglob("*") if ".git" not in p.parts and p.is_file()}


REPOSITORY_FILE_NAMES = _repository_file_names()


def resolves(name: str, naming_file: Path) -> bool:
    """A path resolves relative to the file naming it, to the repository root or to docs/;
    a bare name (``ddr.lark``, ``camera.py`` in a table of a package's files) resolves
    when the repository has a file of that name."""
    if any((base / name).exists() for base in (naming_file.parent, ROOT, DOCS)):
        return True
    return "/" not in name and name in REPOSITORY_FILE_NAMES


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_every_relative_link_and_image_of_a_page_is_a_repository_file(page):
    missing = [t for t in markdown_links(page) if t and not (page.parent / t).exists()]
    assert missing == [], f"{_rel(page)} links to files the repository does not have"


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_every_file_a_page_names_is_a_repository_file(page):
    text = page.read_text(encoding="utf-8")
    names = named_files(text)
    if _rel(page) in POVRAY_CORPUS_PAGES:
        names = {n for n in names if not POVRAY_FILE.search(n)}
    missing = sorted(n for n in names if not resolves(n, page))
    assert missing == [], f"{_rel(page)} names files the repository does not have"


@pytest.mark.parametrize("source", SOURCES, ids=_rel)
def test_every_file_a_docstring_or_comment_names_is_a_repository_file(source):
    missing = sorted(n for n in named_files(comment_text(source)) if not resolves(n, source))
    assert missing == [], f"{_rel(source)} cites files the repository does not have"


@pytest.mark.parametrize("path", PAGES + SOURCES, ids=_rel)
def test_nothing_reads_or_links_the_authors_shared_design_folder(path):
    assert "../shared" not in path.read_text(encoding="utf-8")


# The checker itself, as a specification: (text, names it must find).
NAMING_CASES = [
    ("see docs/solver.md, \"Step\"", {"docs/solver.md"}),
    ("(renderer/vectors.py)", {"renderer/vectors.py"}),
    ("`examples/saturated.pov`", {"examples/saturated.pov"}),
    ("POV-Ray's source/backend/render/trace.cpp", set()),
    ("ddrc scene.ddr -o fixed.pov", set()),
    ("written to bench/results/README.md", set()),
    ("numpy.linalg.norm and solver.ddr.LEAST_CHANGE_POWER", set()),
    ("povray +Iscene.pov +Oout.exr", set()),
    ("<scene>.<device>.summary.json", set()),
    ("design notes in architecture.md", {"architecture.md"}),
]


@pytest.mark.parametrize("text, names", NAMING_CASES)
def test_the_checker_finds_repository_file_names_and_skips_outputs(text, names):
    assert named_files(text) == names


def test_the_benchmark_replaces_only_its_generated_block():
    from bench.run_all import GENERATED_BEGIN, GENERATED_END, replace_generated_block

    page = f"prose before\n{GENERATED_BEGIN}\nold tables\n{GENERATED_END}\nprose after\n"
    new = replace_generated_block(page, "new tables")
    assert new == f"prose before\n{GENERATED_BEGIN}\n\nnew tables\n\n{GENERATED_END}\nprose after\n"
    assert replace_generated_block(new, "new tables") == new


def test_the_benchmarks_page_has_one_generated_block():
    from bench.run_all import GENERATED_BEGIN, GENERATED_END

    text = (DOCS / "benchmarks.md").read_text(encoding="utf-8")
    assert text.count(GENERATED_BEGIN) == 1 and text.count(GENERATED_END) == 1
    assert text.index(GENERATED_BEGIN) < text.index(GENERATED_END)
