"""The scenario's own sections: `misalignment` (what the fixture and the grasp get wrong) and
`run` (what to simulate and how long). (The base of an experiment's section,
`ExperimentSection`, is beside the `Scenario` that carries it, in `scenario.model`.)

Fields are declared once with `screwbench.units.param` (SI values, the file's unit, bounds);
the cell's section is `screwbench.cell.CellConfig`, the sensor's `SensorConfig`, the
controller's `screwbench.control.ControllerConfig`.
"""

from __future__ import annotations

from dataclasses import dataclass

from screwbench.cell.error_control import (
    LIMIT_M,
    MAX_HALVINGS,
    STALL_HALVINGS,
    TRIP_M,
    TRIP_SETTLED,
)
from screwbench.errors import ConfigError
from screwbench.units import check_bounds, param, to_file

Vec2 = tuple[float, float]
# Misalignment the model is built for: a tilt of the hole or the peg up to 10 deg (the stages'
# tilt rule, the admittance's rotation increments and Eq. 40 are small-angle; the paper's cell
# and docs/jamming.md study below 2 deg, where the wedge already jams), an offset up to 10 mm
# (beyond the 1 mm chamfer the peg lands on the top plate and misses, a result; beyond 10 mm it
# would land off the plate's 30 mm width).
MAX_TILT_DEG = 10.0
MAX_OFFSET_MM = 10.0
# A run: depths up to 1 m (`cell.hole_depth_mm`'s bound; the hole's own depth is checked), MuJoCo
# steps up to 10 ms (20 times the converged 0.5 ms: contacts are long unresolved there), times
# up to a day of simulated time, an approach from at most 100 mm above the chamfer.
MAX_DEPTH_MM = 1000.0
MAX_STEP_MS = 10.0
MAX_TIME_S = 86400.0


@dataclass(frozen=True, kw_only=True)
class Misalignment:
    """Pose errors that the controller does not know (file: mm, deg).

    `peg_offset_mm` is the peg mounted off-centre in the gripper: the offset d between the peg
    axis and the tool axis the arm turns it about (Eq. 26-29's axis offset, d = its norm).
    `draw_tilt_deg: [lo, hi]` draws the hole tilt per `run.seed` instead of setting it: its
    magnitude uniform in [lo, hi], its azimuth uniform over 0-360 deg (the direction of a
    fixture error is unknown); `draw_offset_mm: [lo, hi]` likewise draws the hole offset's
    magnitude and direction, and `draw_peg_offset_mm: [lo, hi]` the peg's offset in the gripper
    (the axis offset d of Eq. 26-27). The draw is recorded in summary.json (`hole_pose_error`);
    the ranges a real cell's fixturing spans are in docs/cell_parameters.md.
    `random_tilt_deg` and `random_offset_mm` are standard deviations of a hole tilt (random
    direction) and a hole offset (each axis) drawn from `run.seed` and added to the above: the
    run-to-run scatter of a real cell's fixturing.
    """

    hole_offset_m: Vec2 = param((0.0, 0.0), "mm", ge=-MAX_OFFSET_MM, le=MAX_OFFSET_MM)
    hole_tilt_rad: float = param(0.0, "deg", ge=-MAX_TILT_DEG, le=MAX_TILT_DEG)
    hole_tilt_azimuth_rad: float = param(0.0, "deg", ge=-360, le=360)
    draw_tilt_rad: Vec2 | None = param(None, "deg", ge=0, le=MAX_TILT_DEG)
    draw_offset_m: Vec2 | None = param(None, "mm", ge=0, le=MAX_OFFSET_MM)
    draw_peg_offset_m: Vec2 | None = param(None, "mm", ge=0, le=MAX_OFFSET_MM)
    peg_offset_m: Vec2 = param((0.0, 0.0), "mm", ge=-MAX_OFFSET_MM, le=MAX_OFFSET_MM)
    peg_tilt_rad: float = param(0.0, "deg", ge=-MAX_TILT_DEG, le=MAX_TILT_DEG)
    peg_tilt_azimuth_rad: float = param(0.0, "deg", ge=-360, le=360)
    random_tilt_rad: float = param(0.0, "deg", ge=0, le=MAX_TILT_DEG / 2)
    random_offset_m: float = param(0.0, "mm", ge=0, le=MAX_OFFSET_MM / 2)

    def validate(self, prefix: str = "misalignment") -> None:
        """Raise `ConfigError` naming the first invalid field."""
        check_bounds(self, prefix)
        for name, d in DRAWN.items():
            span = getattr(self, name)
            if span is not None and not span[0] <= span[1]:
                shown = to_file(span, d.unit)
                raise ConfigError(
                    f"{prefix}.{d.key}", f"must be [lo, hi] with 0 <= lo <= hi, got {shown}"
                )

    def overridden_draws(self) -> list[tuple[str, str]]:
        """(set key, drawn key) of every drawn range a set (non-zero) value replaces:
        `draw_tilt_deg` under a set `hole_tilt_deg`, and so on (a set value wins; summary.json
        notes it)."""
        return [
            (d.set_key, d.key)
            for name, d in DRAWN.items()
            if getattr(self, name) is not None and self._set(d.set_field)
        ]

    def drawn(self, name: str) -> bool:
        """Whether the range `name` (a key of `DRAWN`) is drawn: given, and not overridden."""
        return getattr(self, name) is not None and not self._set(DRAWN[name].set_field)

    def _set(self, what: str) -> bool:
        value = getattr(self, what)
        return any(value) if isinstance(value, tuple) else value != 0


@dataclass(frozen=True)
class Drawn:
    """A drawn range of `Misalignment`: its file key and unit, and the value (field and file
    key) that replaces the draw when it is set."""

    key: str
    unit: str
    set_field: str
    set_key: str


DRAWN = {
    "draw_tilt_rad": Drawn("draw_tilt_deg", "deg", "hole_tilt_rad", "hole_tilt_deg"),
    "draw_offset_m": Drawn("draw_offset_mm", "mm", "hole_offset_m", "hole_offset_mm"),
    "draw_peg_offset_m": Drawn("draw_peg_offset_mm", "mm", "peg_offset_m", "peg_offset_mm"),
}


@dataclass(frozen=True, kw_only=True)
class RunConfig:
    """What to simulate and how long.

    `depth_mm` is the peg-tip depth below the chamfer bottom at which the run ends; `window_mm`
    the depth range of the summary means; `jam_time_s` how long the depth may stall while the
    axial force holds at the reference before the run is called jammed. Stalled means slower than
    `jam_speed_fraction` of v_a: a peg creeping at 3 % of v_a against a 100 N push is stuck (it
    takes minutes for the last millimetre, where the time limit would call it jammed anyway).
    `timestep_ms` is MuJoCo's step; `mouth_timestep_ms` an optional finer one while the tip
    crosses the chamfer and the edge round (`null`, the default: `timestep_ms` throughout, the
    error control refining where a contact needs it): there a sliding contact can lift for a
    step and the released peg lands a * dt^2 deep, 16 um at 0.5 ms under a 10 N push on the
    0.15 kg peg (docs/jamming.md, "contact passed through").
    `seed` seeds every draw of the run (fixture error, sensor noise, bias and drift): an
    integer in [0, 2^32 - 1].
    `prune_pairs`: each control period, only the wall, edge and chamfer pairs the peg can reach
    before the next are evaluated (`cell.reach`); a run is bit-identical with it off (every
    staged pair evaluated every step), only slower. A check, not a physical setting.
    `error_control`: a control period that leaves a contact deeper than `error_trip_um` (2 um,
    the converged contact's penetration at 300 N of side load; at most the validity limit,
    3.5 um) and not at rest under its load (a landing: `cell.error_control.settled`) is
    stepped again from its start at half the step, up to `error_max_halvings` times
    (`cell.error_control`); the level is kept for the periods after and relaxed when they
    do not trip. A numerical device: off, a pressed peg that a contact lets go of can
    land tens of micrometres into a wall. `error_trip_settled` true: a contact at rest under
    its load deeper than the trip refines the period too (the rule before issue 36's fifth
    session). While the peg stalls against the push (the jam's condition for 0.25 s) its
    periods start at `error_stall_halvings` at least (0, the default: off; 3 until issue 36's
    fifth session: 62.5 us).
    """

    depth_m: float = param(30.0, "mm", gt=0, le=MAX_DEPTH_MM)
    window_m: Vec2 = param((22.0, 28.0), "mm", ge=0, le=MAX_DEPTH_MM)
    timestep_s: float = param(0.5, "ms", gt=0, le=MAX_STEP_MS)
    mouth_timestep_s: float | None = param(None, "ms", gt=0, le=MAX_STEP_MS)
    seed: int = param(0, ge=0, le=2**32 - 1)
    jam_time_s: float = param(2.0, "s", gt=0, le=MAX_TIME_S)
    jam_speed_fraction: float = param(0.1, gt=0, lt=1)
    approach_m: float = param(1.0, "mm", ge=0, le=100)
    max_time_s: float | None = param(None, "s", gt=0, le=MAX_TIME_S)
    prune_pairs: bool = True
    error_control: bool = True
    # no looser than the validity limit (`sim.validity.PENETRATION_LIMIT_M`, 3.5 um)
    error_trip_m: float = param(1e6 * TRIP_M, "um", gt=0, le=1e6 * LIMIT_M)
    error_max_halvings: int = param(MAX_HALVINGS, ge=1, le=6)
    error_stall_halvings: int = param(STALL_HALVINGS, ge=0, le=6)
    error_trip_settled: bool = TRIP_SETTLED

    def validate(self, prefix: str = "run") -> None:
        """Raise `ConfigError` naming the first invalid field."""
        check_bounds(self, prefix)
        lo, hi = self.window_m
        if not lo < hi <= self.depth_m:
            raise ConfigError(
                f"{prefix}.window_mm",
                f"must satisfy 0 <= lo < hi <= run.depth_mm, got {to_file(self.window_m, 'mm')}",
            )
        if self.error_stall_halvings > self.error_max_halvings:
            raise ConfigError(
                f"{prefix}.error_stall_halvings",
                f"{self.error_stall_halvings} is more than {prefix}.error_max_halvings "
                f"({self.error_max_halvings}): a stall is stepped at most at the finest step",
            )

    @property
    def window_mm(self) -> tuple[float, float]:
        """The summary window in the table's unit (mm), as the file wrote it."""
        lo, hi = to_file(self.window_m, "mm")
        return lo, hi
