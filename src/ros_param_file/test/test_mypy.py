"""
mypy on this package with the repository's mypy.ini (as ament_mypy would run it).

ament_mypy needs mypy, which is not in ROS 2 Jazzy's install; the repository pins it in
requirements.txt.
"""

import importlib.util
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1]


def mypy_command() -> list[str]:
    """Return the mypy of this interpreter, of PATH or of the repository's .venv."""
    if importlib.util.find_spec('mypy') is not None:
        return [sys.executable, '-m', 'mypy']
    found = shutil.which('mypy')
    if found:
        return [found]
    for parent in PACKAGE_DIR.parents:
        if (parent / '.venv' / 'bin' / 'mypy').exists():
            return [str(parent / '.venv' / 'bin' / 'mypy')]
    pytest.fail('mypy not found: scripts/setup.sh installs the version pinned in requirements.txt')


def config_file() -> Path:
    """Return the repository's mypy.ini (the first one above this package)."""
    for parent in PACKAGE_DIR.parents:
        if (parent / 'mypy.ini').exists():
            return parent / 'mypy.ini'
    pytest.fail(f'no mypy.ini above {PACKAGE_DIR}')


@pytest.mark.linter
@pytest.mark.mypy
def test_mypy():
    package = PACKAGE_DIR / PACKAGE_DIR.name
    config = config_file()
    # the cache beside mypy.ini, shared with .ci/run's mypy (run from the repository root)
    cache = config.parent / '.mypy_cache'
    cmd = mypy_command() + ['--config-file', str(config), '--cache-dir', str(cache), str(package)]
    run = subprocess.run(cmd, capture_output=True, text=True, cwd=PACKAGE_DIR)
    assert run.returncode == 0, f'mypy found:\n{run.stdout}{run.stderr}'
