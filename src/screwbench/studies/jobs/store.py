"""Finished rows on disk: rows/<name>.json under a sweep folder (`RowStore`, the resumable
record), and results.csv / results.parquet assembled from them (`write_results`)."""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path

from screwbench.outputs.folders import write_file
from screwbench.studies.jobs.job import Row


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
