"""The name clash, guarded: a foreign top-level ``robot`` (robotframework installs one) first
on sys.path makes the CLI say so in one line, with the fix, instead of failing somewhere."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from moving_slide.installation import PACKAGES, check_packages

ROOT = Path(__file__).resolve().parents[1]


def test_this_installation_has_no_clash():
    check_packages()


@pytest.mark.parametrize("name", PACKAGES[:3])
def test_a_foreign_package_first_on_the_path_is_named_with_the_fix(tmp_path, name):
    fake = tmp_path / name
    fake.mkdir()
    (fake / "__init__.py").write_text('"""a package of another distribution"""\n')
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT)])}
    done = subprocess.run([sys.executable, "-m", "scenarios", "--help"], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=120)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 1 and done.stdout == ""
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"moving-slide: error: the package '{name}' Python imports, "
                               f"{fake / '__init__.py'}, is not moving-slide's")
    assert "virtual environment of its own" in lines[0] and "python3 -m venv" in lines[0]
