"""The logs of one calibration checked together before anything runs (`log_set`), and what the
fit tells as it goes: two files of one name in two folders are two logs, a file given twice,
a log whose F_z reads along the insertion (flipped, another frame) and a set of logs without
contact are refused (exit 2, one line, nothing written); a Ctrl-C says the runs it keeps; the
progress starts with a bound on the runs and their time; the figures' axes carry their units.

The logs are screwbench's own (`synthesize_log`, 5 mm deep: a run in ~0.3 s) and edits of
them: the refusals come before anything is simulated."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from conftest import SCENARIOS, one_line_error, run_cli
from screwbench.calibration import (
    MeasuredLogError,
    calibrate,
    read_log,
    synthesize_log,
)
from screwbench.calibration.fit import most_runs
from screwbench.calibration.keys import parse_fit
from screwbench.calibration.log_set import (
    SIGN_FRACTION,
    check_contacts,
    contact_of,
    distinct_labels,
    job_tags,
)
from screwbench.calibration.residual import free_space_span
from screwbench.errors import EXIT_INTERRUPTED
from screwbench.scenario import load_scenario

TABLE5 = SCENARIOS / "table5.yaml"
# A 5 mm insertion into a bore tilted 0.6 deg: the peg touches its side at 2.0 mm, 1 mm into
# the window, and wedges at 4.5 mm (-80 N).
HOLE = [
    "misalignment.draw_tilt_deg=null",
    "misalignment.draw_offset_mm=null",
    "misalignment.draw_peg_offset_mm=null",
    "misalignment.hole_tilt_deg=0.6",
    "misalignment.hole_tilt_azimuth_deg=30",
]
CELL = ["run.depth_mm=5", "run.window_mm=[1, 5]", *HOLE]
FIXED = [s for s in HOLE if s.startswith("misalignment.hole")] + HOLE[:3]
FIT = ["--fit", "cell.friction", *(a for s in FIXED for a in ("--set", s))]
MOUTH_MM = 1.0  # Table 5's chamfer depth
WINDOW = (1.0, 4.0)  # the fits' window, before the wedge: their runs 4 mm deep, ~0.1 s each


@pytest.fixture(scope="module")
def log(tmp_path_factory) -> Path:
    """A linear insertion's log at mu 0.2 with the sensor's noise, zero and drift."""
    folder = tmp_path_factory.mktemp("logs")
    hidden = [*CELL, "cell.friction=0.2", "controller.strategy=linear"]
    return synthesize_log(TABLE5, folder / "trial.csv", hidden, seed=3)


def edited(log: Path, path: Path, edit) -> Path:
    """`log` with `edit(depth_mm, wrench)` applied to its rows in place (the header kept)."""
    lines = log.read_text().splitlines()
    header = [
        f"# label: {path.stem}" if line.startswith("# label:") else line
        for line in lines
        if line.startswith("#")
    ]
    names, *rows = [line for line in lines if not line.startswith("#")]
    values = np.array([[float(v) for v in row.split(",")] for row in rows])
    edit(values[:, 1], values[:, 2:])
    body = [",".join(repr(float(v)) for v in row) for row in values]
    path.write_text("\n".join([*header, names, *body]) + "\n")
    return path


def flipped(depth_mm: np.ndarray, wrench: np.ndarray) -> None:
    wrench[:, 2] *= -1.0  # a sensor's z out of the hole: the tool frame's z flipped


def untouched(depth_mm: np.ndarray, wrench: np.ndarray) -> None:
    """The wrench of a peg that never touches: the approach's readings (noise, zero) again."""
    free = np.flatnonzero(depth_mm < -MOUTH_MM - 0.25)
    wrench[:] = wrench[free[np.arange(len(wrench)) % len(free)]]


def command(*args: str, out: Path) -> list[str]:
    return ["calibrate", str(TABLE5), *FIT, "--max-evaluations", "1", *args, "--out", str(out)]


# -- the same name, the same file -------------------------------------------------------------


def test_two_logs_of_one_file_name_in_two_folders_are_two_logs(log, tmp_path):
    """a/trial.csv and b/trial.csv (the same header label too) get labels and runs of their
    own, told apart by their folders, and their runs go (before the fix: "sweep: job names
    must be unique" and an empty --out left behind)."""
    paths = []
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        paths.append(Path(shutil.copy(log, tmp_path / folder / "trial.csv")))
    logs = distinct_labels([read_log(p) for p in paths])
    assert [x.label for x in logs] == ["trial (a)", "trial (b)"]
    assert job_tags(logs) == ["trial_a", "trial_b"]

    class EnoughError(Exception):
        pass

    def progress(line: str) -> None:
        if "runs done" in line:
            raise EnoughError(line)  # the first batch ran: the names went through the sweep

    with pytest.raises(EnoughError, match="8 runs done, 8 simulated"):
        calibrate(
            TABLE5,
            paths,
            fit=["cell.friction"],
            fixed=FIXED,
            out=tmp_path / "cal",
            window_mm=WINDOW,
            workers=2,
            progress=progress,
        )
    runs = sorted(p.name.split("-")[0] for p in (tmp_path / "cal/evaluations/runs").iterdir())
    assert runs == ["trial_a"] * 4 + ["trial_b"] * 4  # the seed scatter's 4 runs per log


@pytest.mark.parametrize("again", ["{log}", "{folder}/./{name}", "{link}"])
def test_a_log_given_twice_is_refused_naming_it(log, tmp_path, again):
    link = tmp_path / "link.csv"
    link.symlink_to(log)
    second = again.format(log=log, folder=log.parent, name=log.name, link=link)
    out = tmp_path / "cal"
    err = one_line_error(run_cli(*command("--measured", str(log), second, out=out), cwd=tmp_path))
    assert "--measured" in err and str(log) in err and "twice" in err
    assert not out.exists()


# -- the F_z sign ------------------------------------------------------------------------------


def test_screwbench_logs_read_against_the_insertion_in_contact(log):
    """The sign check's physics: in contact the environment pushes the peg back (tool frame,
    z the insertion direction), F_z well below its free-space reading."""
    measured = read_log(log)
    free = free_space_span(measured.depth_mm, measured.wrench, MOUTH_MM)
    contact = contact_of(measured, free, (1.0, 5.0))
    assert free is not None and contact.in_window
    assert 1.5 < contact.first_mm < 2.5  # the tilted bore's wall, 1 mm into the window
    assert contact.mean_fz_n < -0.9 * contact.mean_force_n  # the wedge: F_z takes the load
    keys = parse_fit(["cell.friction"], load_scenario(TABLE5).to_dict())
    assert check_contacts([measured], [contact], [(1.0, 5.0)], keys) == []
    # The side contact before the wedge, light: F_z still pushes back, the friction on it; the
    # same flipped is refused (a margin in N, not of the contact force, would let it through).
    before = np.maximum.accumulate(measured.depth_mm) < 4.3
    side = replace(measured, depth_mm=measured.depth_mm[before], wrench=measured.wrench[before])
    light = contact_of(side, free, (1.0, 4.3))
    assert light.in_window and light.mean_force_n < 2.0
    assert light.mean_fz_n < -SIGN_FRACTION * light.mean_force_n
    assert check_contacts([side], [light], [(1.0, 4.3)], keys) == []
    wrench = side.wrench * [1, 1, -1, 1, 1, 1]
    upside = replace(side, wrench=wrench)
    with pytest.raises(MeasuredLogError, match="column fz_n: in contact"):
        check_contacts([upside], [contact_of(upside, free, (1.0, 4.3))], [(1.0, 4.3)], keys)


def test_a_log_whose_fz_reads_along_the_insertion_is_refused(log, tmp_path):
    """The same log with fz_n's sign flipped (before the fix: fitted, friction driven to its
    0.02 bound): exit 2 naming the file and the column, saying to flip it or check the
    frame, nothing written."""
    bad = edited(log, tmp_path / "flipped.csv", flipped)
    out = tmp_path / "cal"
    err = one_line_error(run_cli(*command("--measured", str(bad), out=out), cwd=tmp_path))
    assert err.startswith(f"screwbench: {bad}: column fz_n: ")
    assert "flip the sign" in err and "frame" in err
    assert not out.exists()


# -- no contact --------------------------------------------------------------------------------


def test_logs_without_contact_are_refused_and_one_among_others_is_a_warning(log, tmp_path):
    """A log whose peg never touches (the approach's readings all the way down) can not
    constrain friction: alone it is refused naming it (before the fix: exit 0, no word);
    beside a log with contact it is a warning naming it; fitting only the sensor's keys
    (which its free-space reading measures) it is accepted."""
    bare = edited(log, tmp_path / "bare.csv", untouched)
    out = tmp_path / "cal"
    err = one_line_error(run_cli(*command("--measured", str(bare), out=out), cwd=tmp_path))
    assert err.startswith(f"screwbench: {bare}: ") and "no contact" in err
    assert not out.exists()

    logs = [read_log(log), read_log(bare)]
    frees = [free_space_span(x.depth_mm, x.wrench, MOUTH_MM) for x in logs]
    windows = [(1.0, 3.0)] * 2
    contacts = [contact_of(x, f, w) for x, f, w in zip(logs, frees, windows, strict=True)]
    assert [c.in_window for c in contacts] == [True, False]
    tree = load_scenario(TABLE5).to_dict()
    friction = parse_fit(["cell.friction"], tree)
    (warning,) = check_contacts(logs, contacts, windows, friction)
    assert warning.startswith("bare: no contact") and "friction" in warning
    bias = parse_fit(["sensor.bias_n[2]"], tree)
    assert len(check_contacts(logs[1:], contacts[1:], windows[1:], bias)) == 1


# -- what the fit tells as it goes -------------------------------------------------------------


def test_an_interrupt_says_how_many_runs_it_keeps(log, tmp_path, monkeypatch):
    """Ctrl-C in the fit's second batch of runs (the first, the seed scatter's 4 runs, done):
    exit 130 and a line saying the 4 runs kept in the folder (before the fix: "0 of 1 runs
    kept", the interrupted batch's count)."""
    from screwbench.jobs import runner

    real, calls = runner.run_jobs, []

    def stopped_at_the_second(scenario, jobs, out_dir, **kwargs):
        calls.append(len(jobs))
        if len(calls) == 2:
            raise runner.SweepInterruptedError(0, len(jobs))
        return real(scenario, jobs, out_dir, **kwargs)

    monkeypatch.setattr(runner, "run_jobs", stopped_at_the_second)
    out = tmp_path / "cal"
    args = ("--measured", str(log), "--workers", "2", "--window", "1:4")
    result = run_cli(*command(*args, out=out), cwd=tmp_path)
    assert result.returncode == EXIT_INTERRUPTED, result.stderr
    line = result.stderr.strip().splitlines()[-1]
    kept = len(list((out / "evaluations" / "rows").glob("*.json")))
    assert calls == [4, 1] and kept == 4
    assert f"interrupted: {kept} runs of the calibration kept" in line, line
    assert "run the same command" in line


@pytest.fixture(scope="module")
def fitted(log, tmp_path_factory):
    """A short fit of friction (one evaluation a stage) and its progress lines."""
    lines: list[str] = []
    cal = calibrate(
        TABLE5,
        [log],
        fit=["cell.friction"],
        fixed=FIXED,
        out=tmp_path_factory.mktemp("fit") / "cal",
        window_mm=WINDOW,
        workers=2,
        max_evaluations=1,
        progress=lines.append,
    )
    return cal, lines


@pytest.mark.xdist_group("fitted")  # one worker: the fit once
def test_the_progress_starts_with_a_bound_on_the_runs_and_their_time(fitted):
    """Before the first run the progress says at most how many runs the fit takes and about
    how long; the fit stays within it, and each batch's line counts against it."""
    cal, lines = fitted
    bound = most_runs(1, 1, 1)
    assert lines[0].startswith(f"1 log, 1 key: at most {bound} runs")
    assert " s" in lines[0].split("a run about")[1] and "worker" in lines[0]
    assert cal.evaluations <= bound
    batches = [line for line in lines if "runs done" in line or "run done" in line]
    assert batches and all(f"of at most {bound} runs in all" in b for b in batches)
    assert f"({cal.evaluations} of at most {bound}" in batches[-1]


@pytest.mark.xdist_group("fitted")  # one worker: the fit once
def test_every_axis_of_the_figures_says_its_quantity_and_unit(fitted):
    from screwbench.calibration.outputs import figure

    cal, _ = fitted
    axes = figure(cal, 0).axes
    units = [label.get_ylabel().rsplit("(", 1)[-1] for label in axes]
    assert units == ["N)"] * 3 + ["N m)"] * 3
    assert [ax.get_ylabel()[:3] for ax in axes] == ["F_x", "F_y", "F_z", "M_x", "M_y", "M_z"]
    assert all("depth" in ax.get_xlabel() and "(mm)" in ax.get_xlabel() for ax in axes[3:])
