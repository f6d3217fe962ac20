"""
ament_flake8's check of this package, run with ruff.

ament_flake8 cannot run on ROS 2 Jazzy as installed: flake8 and its plugins (flake8-builtins,
-comprehensions, -docstrings, -import-order, -quotes) are not in /opt/ros/jazzy. The repository's
ruff.toml, found by ruff's upward search from this package, selects the same rule sets with
ament_flake8.ini's settings (docs/ARCHITECTURE.md, "Lint").
"""

import importlib.util
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1]


def ruff_command() -> list[str]:
    """Return the ruff of this interpreter, of PATH or of the repository's .venv."""
    if importlib.util.find_spec('ruff') is not None:
        return [sys.executable, '-m', 'ruff']
    found = shutil.which('ruff')
    if found:
        return [found]
    for parent in PACKAGE_DIR.parents:
        if (parent / '.venv' / 'bin' / 'ruff').exists():
            return [str(parent / '.venv' / 'bin' / 'ruff')]
    pytest.fail('ruff not found: scripts/setup.sh installs the version pinned in requirements.txt')


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    cmd = ruff_command() + ['check', '--no-cache', '--output-format', 'concise', str(PACKAGE_DIR)]
    run = subprocess.run(cmd, capture_output=True, text=True, cwd=PACKAGE_DIR)
    assert run.returncode == 0, f'ruff check (flake8 rules) found:\n{run.stdout}{run.stderr}'
