"""
No function over 80 lines in src/ and scripts/ (issue 23).

The packages' unit tests (src/*/test, moved there from tests/) are tests, out of the rule as they
were in tests/.

A measured hot loop may stay whole if its def line carries a `# hot path:` comment that gives
the measured cost of splitting it (a number: the benchmark's figure).
"""

import ast
from pathlib import Path
import re

ROOT = Path(__file__).resolve().parents[1]
MAX_LINES = 80
HOT_PATH = re.compile(r'#\s*hot path:.*\d')
PENDING: set[str] = set()
"""Files left out of the rule while a split is under way on another branch (none now)."""


def long_functions(root: Path = ROOT) -> list[tuple[str, int, str, int]]:
    """Return (path, line, name, lines) of every function over MAX_LINES in src/ and scripts/."""
    tests = {p for p in (root / 'src').glob('*/test') if p.is_dir()}
    found = []
    for top in ('src', 'scripts'):
        for path in sorted((root / top).rglob('*.py')):
            rel = path.relative_to(root).as_posix()
            if '.egg-info' in rel or rel in PENDING or path.parent in tests:
                continue
            text = path.read_text()
            lines = text.splitlines()
            for node in ast.walk(ast.parse(text, rel)):
                if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    continue
                length = node.end_lineno - node.lineno + 1
                if length > MAX_LINES and not HOT_PATH.search(lines[node.lineno - 1]):
                    found.append((rel, node.lineno, node.name, length))
    return found


def test_no_function_over_80_lines():
    found = long_functions()
    assert found == [], '\n'.join(f'{p}:{n} {name}: {k} lines' for p, n, name, k in found)


def test_the_rule_sees_a_long_function_and_a_measured_hot_path(tmp_path):
    body = ''.join(f'    x{i} = {i}\n' for i in range(MAX_LINES))
    (tmp_path / 'src').mkdir()
    (tmp_path / 'scripts').mkdir()
    (tmp_path / 'src' / 'long.py').write_text(f'def long():\n{body}')
    (tmp_path / 'scripts' / 'hot.py').write_text(
        f'def hot():  # hot path: splitting it costs 12 % (bench)\n{body}'
    )
    (tmp_path / 'scripts' / 'short.py').write_text('def short():\n    return 1\n')
    (tmp_path / 'src' / 'pkg' / 'test').mkdir(parents=True)
    (tmp_path / 'src' / 'pkg' / 'test' / 'test_long.py').write_text(f'def test_long():\n{body}')
    assert long_functions(tmp_path) == [('src/long.py', 1, 'long', MAX_LINES + 1)]
