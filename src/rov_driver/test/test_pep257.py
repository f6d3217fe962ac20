"""
ament_pep257's check of this package, run with ruff.

ament_pep257 needs pydocstyle, which is not in ROS 2 Jazzy's install. ruff's D rules with the
repository's ruff.toml (ament's ignore list: D100-D107, D203, D212, D404) are the same check; the
findings of other rules are test_flake8's.
"""

import importlib.util
import json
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


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    cmd = ruff_command() + ['check', '--no-cache', '--output-format', 'json', str(PACKAGE_DIR)]
    run = subprocess.run(cmd, capture_output=True, text=True, cwd=PACKAGE_DIR)
    assert run.returncode in (0, 1), f'ruff failed:\n{run.stderr}'
    found = [f for f in json.loads(run.stdout) if f['code'].startswith('D')]
    report = '\n'.join(
        f'{f["filename"]}:{f["location"]["row"]}: {f["code"]} {f["message"]}' for f in found
    )
    assert not found, f'ruff check (pep257 rules) found {len(found)}:\n{report}'
