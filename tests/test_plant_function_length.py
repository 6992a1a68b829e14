"""The plants read in one screen a function: none in ``sim/plants`` over 60 lines (issue 16).

A function's length is counted from its ``def`` to its last line, its docstring left out: a
long explanation is welcome, a long body is what a newcomer cannot follow. The limit is the one
the physics plant was split to (wheel-ground contact, body dynamics, motors and battery, the
exact steps): a hot path made faster by inlining must still be cut into steps by concern.
"""

from __future__ import annotations

import ast
from pathlib import Path

PLANTS = Path(__file__).resolve().parent.parent / "sim" / "plants"
#: Lines a function may have, its docstring not counted.
LONGEST = 60


def _body_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines from ``def`` to the end, less the docstring's."""
    lines = node.end_lineno - node.lineno + 1
    first = node.body[0]
    if (
        isinstance(first, ast.Expr)
        and isinstance(first.value, ast.Constant)
        and isinstance(first.value.value, str)
    ):
        lines -= first.end_lineno - first.lineno + 1
    return lines


def _long_functions(folder: Path) -> list[str]:
    found = []
    for path in sorted(folder.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                lines = _body_lines(node)
                if lines > LONGEST:
                    found.append(
                        f"{path.relative_to(folder.parent.parent)}:{node.lineno} "
                        f"{node.name}() has {lines} lines"
                    )
    return found


def test_no_plant_function_is_over_60_lines_without_its_docstring():
    assert _long_functions(PLANTS) == [], f"split these by concern (at most {LONGEST} lines)"


def test_the_count_finds_a_long_function_and_leaves_out_its_docstring(tmp_path):
    plants = tmp_path / "sim" / "plants"
    plants.mkdir(parents=True)
    body = "".join(f"    x{i} = {i}\n" for i in range(LONGEST - 1))
    docstring = '    """' + "\n" * 30 + '    """\n'
    (plants / "short.py").write_text(f"def fits():\n{docstring}{body}")
    (plants / "long.py").write_text(f"def too_long():\n{body}    y = 1\n    z = 2\n")
    assert _long_functions(plants) == ["sim/plants/long.py:1 too_long() has 62 lines"]
