"""Every script in benchmarks/, examples/ and tools/ answers `--help` with its usage and does
nothing else (`calibrate_example.py --help` took "--help" as its output folder and started a
calibration; `profile_run.py --help` crashed). The benchmarks' and the example's runs:
tests/test_benchmarks.py."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted(
    p for folder in ("benchmarks", "examples", "tools") for p in (ROOT / folder).glob("*.py")
)

# One interpreter runs each script as `python SCRIPT --help` would (runpy, as __main__): the
# simulation stack they import is imported once (about 2 s in all, not 1 s a script).
CHILD = """
import contextlib, io, json, runpy, sys
answers = {}
for script in sys.argv[1:]:
    sys.argv = [script, "--help"]
    out, err, code = io.StringIO(), io.StringIO(), None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            runpy.run_path(script, run_name="__main__")
        except SystemExit as exc:
            code = exc.code
        except BaseException as exc:
            code = f"{type(exc).__name__}: {exc}"
    answers[script] = [code, out.getvalue(), err.getvalue()]
print(json.dumps(answers))
"""


def test_every_script_answers_help_and_writes_nothing(tmp_path):
    assert len(SCRIPTS) >= 15
    child = subprocess.run(
        [sys.executable, "-c", CHILD, *map(str, SCRIPTS)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert child.returncode == 0, child.stderr
    answers = json.loads(child.stdout)
    for script in SCRIPTS:
        code, out, err = answers[str(script)]
        # exit 0 from argparse's --help (None: the script ran to its end without exiting)
        assert code == 0, f"{script.name} --help: exit {code!r}\n{err}"
        assert out.startswith(f"usage: {script.name} "), f"{script.name} --help: {out[:200]!r}"
    assert list(tmp_path.iterdir()) == []  # (calibrate_example wrote ./--help/logs/...)
