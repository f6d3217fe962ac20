"""
The package dependency graph (docs/ARCHITECTURE.md, "Packages and what each may import").

Each package imports only the repository packages its package.xml declares as exec_depend, the
declared graph has no cycle, and the vehicle side on a real vehicle (rov_driver) needs no
simulator and no evaluation.
"""

import ast
from pathlib import Path
import re

ROOT = Path(__file__).resolve().parents[1]


def packages(root: Path = ROOT) -> list[str]:
    return sorted(p.parent.name for p in (root / 'src').glob('*/package.xml'))


def declared(pkg: str, known: list[str], root: Path = ROOT) -> set[str]:
    """Return the repository packages that src/<pkg>/package.xml names as exec_depend."""
    xml = (root / 'src' / pkg / 'package.xml').read_text()
    return {d for d in re.findall(r'<exec_depend>([\w-]+)</exec_depend>', xml) if d in known}


def imported(pkg: str, known: list[str], root: Path = ROOT) -> set[str]:
    """Return the other repository packages that the modules of src/<pkg>/<pkg> import."""
    found = set()
    for path in (root / 'src' / pkg / pkg).rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            found |= {n.split('.')[0] for n in names}
    return (found & set(known)) - {pkg}


def closure(pkg: str, graph: dict[str, set[str]]) -> set[str]:
    """Return every package `pkg` depends on, directly or not."""
    seen: set[str] = set()
    todo = list(graph[pkg])
    while todo:
        p = todo.pop()
        if p not in seen:
            seen.add(p)
            todo += graph[p]
    return seen


def test_every_import_is_declared():
    known = packages()
    undeclared = {p: imported(p, known) - declared(p, known) for p in known}
    assert {p: s for p, s in undeclared.items() if s} == {}


def test_the_graph_has_no_cycle_and_the_driver_no_simulator():
    known = packages()
    graph = {p: declared(p, known) for p in known}
    assert [p for p in known if p in closure(p, graph)] == []
    assert {'rov_sim', 'rov_eval', 'rov_bringup'} & closure('rov_driver', graph) == set()
    assert 'rov_eval' not in closure('rov_bringup', graph)
    assert 'rov_bringup' in closure('rov_eval', graph)


def test_the_checks_see_an_undeclared_import_and_a_cycle(tmp_path):
    for name, deps, code in (('a', ['b'], 'import b.x\n'), ('b', ['a'], 'from c import y\n')):
        (tmp_path / 'src' / name / name).mkdir(parents=True)
        (tmp_path / 'src' / name / name / 'm.py').write_text(code)
        (tmp_path / 'src' / name / 'package.xml').write_text(
            ''.join(f'<exec_depend>{d}</exec_depend>' for d in deps)
        )
    (tmp_path / 'src' / 'c' / 'c').mkdir(parents=True)
    (tmp_path / 'src' / 'c' / 'package.xml').write_text('')
    known = packages(tmp_path)
    assert known == ['a', 'b', 'c']
    assert imported('b', known, tmp_path) - declared('b', known, tmp_path) == {'c'}
    graph = {p: declared(p, known, tmp_path) for p in known}
    assert 'a' in closure('a', graph) and 'c' not in closure('a', graph)
