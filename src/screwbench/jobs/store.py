"""Finished rows on disk: rows/<name>.json under a sweep folder (`RowStore`, the resumable
record), results.csv / results.parquet assembled from them (`write_results`), and the row
itself (`Row`, JSON values) with its typed readers (`row_text`, `row_number`)."""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path

from screwbench.json_types import JsonValue
from screwbench.outputs.folders import write_file

# A row of a sweep's results (rows/<name>.json, results.csv): its columns by name, JSON
# values (the run's summary.json as a string in "summary").
Row = dict[str, JsonValue]


def row_text(row: Row, key: str) -> str:
    """A text column of a row ("name", "status"); "" where it has none."""
    value = row.get(key)
    return "" if value is None else str(value)


def row_number(row: Row, key: str) -> float | None:
    """A numeric column of a row; None where it has none (or not a number)."""
    value = row.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value)


def row_strings(row: Row, key: str) -> list[str]:
    """A column of a row that holds a list of texts (the writers); [] where it has none."""
    value = row.get(key)
    return [str(v) for v in value] if isinstance(value, list) else []


def row_prints(row: Row) -> dict[str, str] | None:
    """The fingerprint a row was run with (None: an older row without one)."""
    value = row.get("fingerprint")
    return {k: str(v) for k, v in value.items()} if isinstance(value, dict) else None


class RowStore:
    """rows/<name>.json under a sweep folder: the resumable record of finished jobs."""

    def __init__(self, out_dir: Path) -> None:
        self.dir = Path(out_dir) / "rows"
        self.dir.mkdir(parents=True, exist_ok=True)

    @staticmethod
    def stored(out_dir: Path) -> dict[str, Row]:
        """The rows under `out_dir` (none if it has no rows/), without creating anything."""
        folder = Path(out_dir).expanduser() / "rows"
        return RowStore._read(folder) if folder.is_dir() else {}

    def load(self) -> dict[str, Row]:
        """Every stored row by name (unreadable rows are left out: they are run again)."""
        return self._read(self.dir)

    @staticmethod
    def _read(folder: Path) -> dict[str, Row]:
        rows = {}
        for p in folder.glob("*.json"):
            try:
                rows[p.stem] = json.loads(p.read_text())
            except ValueError:
                continue
        return rows

    def put(self, row: Row) -> None:
        write_file(self.dir / f"{row['name']}.json", json.dumps(row))

    def rows(self, names: Iterable[str]) -> list[Row]:
        return [json.loads((self.dir / f"{n}.json").read_text()) for n in names]


def write_results(rows: list[Row], out_dir: Path) -> None:
    """results.csv and results.parquet: one row per run (the summary JSON as a string column)."""
    import csv

    import pyarrow as pa
    import pyarrow.parquet as pq

    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    columns = {k: [r.get(k) for r in rows] for k in keys}
    out_dir = Path(out_dir)
    # Each file whole or not at all (an interrupt while writing leaves the previous one).
    pq.write_table(pa.table(columns), out_dir / ".results.parquet.tmp")
    os.replace(out_dir / ".results.parquet.tmp", out_dir / "results.parquet")
    with open(out_dir / ".results.csv.tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=[k for k in keys if k != "summary"], extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    os.replace(out_dir / ".results.csv.tmp", out_dir / "results.csv")
