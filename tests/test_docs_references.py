"""Every reference to the paper notes (ERRATA n, THEORY, ROBOT) resolves to a section in docs/.

Users get only the repository, so a citation such as "ERRATA 7", "THEORY" or a note's file
name must land in ``docs/``:

- ``ERRATA n`` (also ``ERRATA n-m`` and ``ERRATA n, m``) -> the heading ``ERRATA n`` of
  docs/errata.md (exactly one per number);
- ``THEORY`` -> docs/theory.md, ``ROBOT`` -> docs/robot.md, a bare ``ERRATA`` ->
  docs/errata.md;
- a note's file name (``errata.md``, ``theory.md``, ``robot.md``, any case, optionally with a
  ``#anchor``) is resolved as a path: ``docs/...`` from the repository root, a bare name
  relative to the citing file. So ``THEORY.md`` in code fails (there is no such file in the
  repository): cite ``docs/theory.md``. Any other ``docs/NAME.md[#anchor]`` must exist too.

Scanned: every .py, .md and .toml file that git tracks or would track (untracked but not
ignored), except this file.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SELF = Path(__file__).resolve().relative_to(ROOT).as_posix()
SCANNED_SUFFIXES = (".py", ".md", ".toml")
NOTES = {"ERRATA": "docs/errata.md", "THEORY": "docs/theory.md", "ROBOT": "docs/robot.md"}
ERRATA_NUMBERS = range(1, 13)

_NUMBER = r"\d+(?!\d)(?!\.\d)"
# ERRATA 7, ERRATA 2-4, ERRATA 6, 7 and 9 (a number followed by ".digit" is not a note)
ERRATA_REF = re.compile(rf"\bERRATA\s+({_NUMBER}(?:\s*(?:-|–|,|and|&)\s*{_NUMBER})*)")
# a bare ERRATA / THEORY / ROBOT: not followed by a number or a file suffix
BARE_REF = re.compile(r"\b(ERRATA|THEORY|ROBOT)\b(?!\s+\d)(?!\.md\b)")
# a path to a note file or to any Markdown file under docs/, with an optional anchor
FILE_REF = re.compile(r"(?<![\w/.-])(/?(?:[\w.-]+/)*(?:errata|theory|robot)\.md|docs/[\w./-]+?\.md)"
                      r"(#[\w-]+)?", re.IGNORECASE)
ERRATA_HEADING = re.compile(r"^#{1,6}\s+ERRATA\s+(\d+)\b", re.MULTILINE)


def repository_files() -> list[str]:
    """Tracked and untracked-but-not-ignored files with a scanned suffix, minus this test."""
    try:
        listing = subprocess.run(
            ["git", "ls-files", "--cached", "--others", "--exclude-standard"],
            cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as error:
        pytest.skip(f"not a git checkout, cannot list the repository's files ({error})")
    return sorted({name for name in listing.splitlines()
                   if name.endswith(SCANNED_SUFFIXES) and name != SELF and (ROOT / name).is_file()})


def slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces -> '-'."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(markdown: str) -> set[str]:
    """Anchors of every heading of a Markdown text (repeated headings get -1, -2, ...)."""
    seen: dict[str, int] = {}
    result = set()
    in_code = False
    for line in markdown.splitlines():
        if line.lstrip().startswith("```"):
            in_code = not in_code
            continue
        match = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if match and not in_code:
            base = slug(match.group(1))
            count = seen.get(base, 0)
            seen[base] = count + 1
            result.add(base if count == 0 else f"{base}-{count}")
    return result


def errata_sections(root: Path = ROOT) -> dict[int, int]:
    """Erratum number -> how many headings of docs/errata.md carry it."""
    path = root / NOTES["ERRATA"]
    counts: dict[int, int] = {}
    if path.is_file():
        for number in ERRATA_HEADING.findall(path.read_text(encoding="utf-8")):
            counts[int(number)] = counts.get(int(number), 0) + 1
    return counts


def expand(numbers: str) -> list[int]:
    """'2-4' -> [2, 3, 4]; '6, 7 and 9' -> [6, 7, 9]."""
    result: list[int] = []
    for part in re.split(r"\s*(?:,|and|&)\s*", numbers):
        bounds = re.split(r"\s*[-–]\s*", part)
        low, high = int(bounds[0]), int(bounds[-1])
        result.extend(range(low, high + 1) if low <= high else [low, high])
    return result


def _resolve_file(reference: str, anchor: str | None, citing: str, root: Path) -> str | None:
    """None if the path (and anchor) exists, else what is wrong."""
    base = root if reference.lower().startswith("docs/") else (root / citing).parent
    target = (base / reference).resolve()
    try:
        relative = target.relative_to(root).as_posix()
    except ValueError:
        return "points outside the repository"
    if not target.is_file() or relative not in {p.relative_to(root).as_posix()
                                                for p in target.parent.iterdir()}:
        wanted = NOTES.get(Path(reference).stem.upper())
        hint = f"; cite {wanted}" if wanted else ""
        return f"no file {relative} in the repository{hint}"
    if anchor and anchor[1:] not in anchors(target.read_text(encoding="utf-8")):
        return f"{relative} has no heading with anchor {anchor}"
    return None


def problems_in(text: str, citing: str, root: Path = ROOT) -> list[str]:
    """Every unresolved note reference of one file's text, as 'file:line: reference: why'."""
    sections = errata_sections(root)
    found = []
    for number, line in enumerate(text.splitlines(), start=1):
        where = f"{citing}:{number}"
        for match in ERRATA_REF.finditer(line):
            for erratum in expand(match.group(1)):
                if sections.get(erratum, 0) != 1:
                    found.append(f"{where}: {match.group(0)!r}: docs/errata.md has "
                                 f"{sections.get(erratum, 0)} headings 'ERRATA {erratum}'")
        for match in BARE_REF.finditer(line):
            if not (root / NOTES[match.group(1)]).is_file():
                found.append(f"{where}: {match.group(0)!r}: {NOTES[match.group(1)]} is missing")
        for match in FILE_REF.finditer(line):
            why = _resolve_file(match.group(1), match.group(2), citing, root)
            if why:
                found.append(f"{where}: {match.group(0)!r}: {why}")
    return found


# a made-up file for the scanner's own test: lines 3-9 are bad, 1, 2 and 10 are good
MADE_UP = (
    "eq. 40 with ERRATA 1; ERRATA 2-4 and ERRATA 6, 7 and 12; THEORY; docs/robot.md",
    "noise (ERRATA 8, 2.2-3.2 s) and docs/theory.md#the-det-root-form",
    "ERRATA 13",                      # no such erratum
    "ERRATA 11-14",                   # 13, 14 missing
    "the Riccati method of THEORY.md",
    "see ROBOT.md and ERRATA.md",
    "docs/theory.md#no-such-heading",
    "docs/nothing.md",
    "as in /work/shared/paper/ROBOT.md",  # the folder users do not have
    "ERRATA 10.5 is not erratum 1",
)


def test_every_note_reference_in_the_repository_resolves() -> None:
    files = repository_files()
    assert "README.md" in files and "synthesis/sysnorm.py" in files   # the scan sees the code
    problems = [problem for name in files
                for problem in problems_in((ROOT / name).read_text(encoding="utf-8"), name)]
    assert not problems, "unresolved note references:\n" + "\n".join(problems)


def test_each_erratum_has_exactly_one_section() -> None:
    assert errata_sections() == {n: 1 for n in ERRATA_NUMBERS}
    for note in NOTES.values():
        assert (ROOT / note).is_file(), note


def test_bad_references_are_caught_and_good_ones_pass() -> None:
    """The scanner itself, on a made-up file: each bad reference is reported, no good one."""
    text = "\n".join(MADE_UP)
    found = problems_in(text, "synthesis/example.py")
    lines = [int(problem.split(":")[1]) for problem in found]
    assert lines == [3, 4, 4, 5, 6, 6, 7, 8, 9], found
    assert "cite docs/theory.md" in found[3]
    assert "cite docs/robot.md" in found[4] and "cite docs/errata.md" in found[5]
    assert "no heading with anchor #no-such-heading" in found[6]
    assert "outside the repository" in found[8]
    # inside docs/ a bare note name is relative to docs/ and resolves
    assert problems_in("see [theory.md](theory.md#strict-anisotropic-norm-bounded-real-lemma)",
                       "docs/errata.md") == []


def test_expansion_and_anchors() -> None:
    assert expand("2-4") == [2, 3, 4]
    assert expand("6, 7 and 9") == [6, 7, 9]
    assert slug("ERRATA 7 — scale before you solve") == "errata-7--scale-before-you-solve"
    assert anchors("# A b\n```\n# not a heading\n```\n## A b\n") == {"a-b", "a-b-1"}
