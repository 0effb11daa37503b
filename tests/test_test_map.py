"""Tests mirror the package: every module of src/screwbench has its test file
(`tests/<package path>/test_<module>.py`, `__init__` as `test_init.py`) or a row in
docs/architecture.md's "Which test covers which module" naming test files that exist."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "screwbench"
TITLE = "## Which test covers which module"


def _own_test(module: Path) -> Path:
    """tests/<package path>/test_<module>.py of a module (`__init__`: test_init.py)."""
    rel = module.relative_to(PACKAGE)
    return ROOT / "tests" / rel.parent / f"test_{rel.stem.strip('_')}.py"


def _map() -> dict[str, list[str]]:
    """The section's rows: module (relative to src/screwbench) -> test files (to tests/)."""
    text = (ROOT / "docs" / "architecture.md").read_text()
    assert TITLE in text, f"docs/architecture.md has no section {TITLE!r}"
    section = text.split(TITLE, 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 2 and cells[0].startswith("`"):
            rows[cells[0].strip("`")] = re.findall(r"`([^`]+\.py)`", cells[1])
    return rows


def test_every_module_has_its_test_file_or_a_row_in_the_map():
    rows = _map()
    missing = [
        str(m.relative_to(PACKAGE))
        for m in sorted(PACKAGE.rglob("*.py"))
        if not _own_test(m).exists() and str(m.relative_to(PACKAGE)) not in rows
    ]
    assert not missing, f"no test file and no row in docs/architecture.md ({TITLE}): {missing}"


def test_the_maps_rows_name_modules_and_test_files_that_exist():
    for module, tests in _map().items():
        assert (PACKAGE / module).is_file(), f"{module}: no such module (a stale row)"
        assert tests, f"{module}: its row names no test file"
        for test in tests:
            assert (ROOT / "tests" / test).is_file(), f"{module}: no test file {test}"
