"""The package's layers (docs/architecture.md): every import of a module, lazy ones included,
points to its own layer or one below; none points up."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
# Bottom to top, as docs/architecture.md draws them: a module belongs to the first entry that
# is its name or a package above it.
LAYERS = [
    ["screwbench.errors", "screwbench.version", "screwbench.json_types"],
    ["screwbench.units", "screwbench.registry"],
    ["screwbench.theory", "screwbench.paper", "screwbench.planner", "screwbench.jamming_diagram",
     "screwbench.iso286"],
    ["screwbench.robots"],
    ["screwbench.cell"],
    ["screwbench.control"],
    ["screwbench.scenario.sections", "screwbench.scenario.conversion", "screwbench.scenario.draws",
     "screwbench.scenario.calibrated",
     "screwbench.scenario.model", "screwbench.scenario.planning", "screwbench.scenario.yaml_io"],
    ["screwbench.provenance"],
    ["screwbench.sim"],
    ["screwbench.outputs.plots", "screwbench.outputs.timeseries"],
    ["screwbench.experiments"],
    ["screwbench.scenario"],  # its package and `loading`: above the experiments' registry
    ["screwbench.outputs"],
    ["screwbench.jobs"],  # the run engine: jobs, store, plan, backends (pool, Dask), sizes
    ["screwbench.studies"],
    ["screwbench.calibration", "screwbench.regression", "screwbench.report"],
    ["screwbench.api", "screwbench.cli", "screwbench.__main__", "screwbench"],
]  # fmt: skip


def _modules() -> dict[str, Path]:
    out = {}
    for path in (SRC / "screwbench").rglob("*.py"):
        parts = path.relative_to(SRC).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def layer_of(name: str) -> int:
    for i, layer in enumerate(LAYERS):
        if any(name == entry or name.startswith(entry + ".") for entry in layer):
            return i
    raise KeyError(name)


def _imports(name: str, path: Path) -> set[str]:
    """The package's modules `name` imports (lazy and TYPE_CHECKING imports included)."""
    return _imports_in(name, path.read_text(), is_package=path.name == "__init__.py")


def _imports_in(name: str, source: str, is_package: bool = False) -> set[str]:
    found = set()
    package = name if is_package else name.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parts, *([node.module] if node.module else [])])
            found |= {base} | {f"{base}.{a.name}" for a in node.names}
    # the closest module of each import; a package's children re-exporting it are not an edge
    return {t for t in found if t in MODULES and t != name and not name.startswith(t + ".")}


def test_every_module_has_a_layer():
    assert all(layer_of(name) >= 0 for name in MODULES)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_module_imports_one_further_up(name):
    mine = layer_of(name)
    up = sorted(t for t in _imports(name, MODULES[name]) if layer_of(t) > mine)
    assert not up, f"{name} (layer {mine}) imports {up} from above"


def test_the_check_can_fail():
    # A lazy import of a study inside a cell module is an edge up four layers.
    source = "def probe():\n    from screwbench.studies import grid\n"
    up = _imports_in("screwbench.cell.frames", source)
    assert up == {"screwbench.studies", "screwbench.studies.grid"}
    assert all(layer_of(t) > layer_of("screwbench.cell.frames") for t in up)
    # and the loader sits above the experiments, whose model sits below them
    assert layer_of("screwbench.scenario.loading") > layer_of("screwbench.experiments.base")
