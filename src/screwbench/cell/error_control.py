"""Error control on the contact: a control period that leaves a contact deeper than the
converged contact allows is stepped again from its start at a finer MuJoCo step.

Why. A free step of a pressed peg lands it as deep as the push carries it in one step: a tip
facet leaves the bore's edge by 0.3 um, the next 0.5 ms step under the compliance chain's push
carries the peg 24 um and it lands 40 um into the wall (issue 24's probe); a free step's
landing depth grows as dt^2. A fixed fine step everywhere pays for the few steps where that
happens in all the others.

How. The period is stepped in chunks (`stepping.REACH_CHECK_S`, 1 ms). Where a chunk ends
with a contact deeper than `trip_m` that is not at rest under its load (`settled`, below: a
landing), the period goes back to its saved start (`mj_getState` / `mj_setState` with MuJoCo's
warm start: `mjSTATE_INTEGRATION`) and is stepped again at half the step, and again at half
that, up to `max_halvings` times. The level a period needed is kept for the next ones (a
wedge that chatters at the coarse step still does a period later) and relaxed one halving
after `relax_periods` periods in a row that did not trip (at the finest step: whose contacts
stayed within the limit or settled, below). The decisions depend only on the state: the same
inputs give bit-identical results.

The trip derives from the converged contact, not from the clearance: the Hertz contact of a
30 mm peg on the bore's wall settles at 0.5-2 um under the loads of a sliding run (measured:
0.92 um at 100 N and 1.97 um at 300 N of side load spread over its contact points,
`cell.probe.side_load_penetration`), so an unsettled contact deeper than `TRIP_M` (2 um) is
one the step did not resolve, and the period is stepped finer. A contact at rest under its
load deeper than that is the converged contact at that load at every step, since its
stiffness is the same at every step (`cell.row_factor`): it does not trip (`trip_settled`
False; with it True it does, the rule until issue 36's fifth session, when the coarse step's
contact was 4.6 times stiffer than the finer steps'; wedges and side loads above 114 N on a
point then took their periods to 15.6 us, and the robustness benchmark 1.5 times the steps).
"The same at every step" holds for the lateral rows, which carry the window's two-point
contact; one row factor serves every row (`cell.row_factor`), so an axial row (the floor)
carries 0.55 k_n at 0.5 ms and 0.88 at 0.125 ms, a 45 deg one (the chamfer) 0.87 and 0.97:
there a settled contact at the coarse step sits up to 15 % deeper than at a fine one.
A wedge carries more than the push on one point: a peg stalled against the 100 N push holds
106-114 N on a contact 2.0 um deep (its equilibrium F / k_n at the 58 N/um Hertz stiffness,
robustness draw 69; docs/robustness.md). What no step can resolve is the limit, `LIMIT_M`:
the converged contact's equilibrium under 200 N on one point (3.45 um at 58 N/um, rounded to
3.5; chosen above the 165 N sensor range and the wedges' measured loads). It is the validity
limit (`sim.validity.PENETRATION_LIMIT_M`). A period still deeper than it, and not settled,
at the end of its finest step is kept and counted (`unresolved`): the run's validity says so.

A stall is the other place where the step could decide the outcome. A peg held still against
the push for the jam watch's time is "jammed"; whether it stays held is the friction's (which
sticks: `ContactConfig.noslip_iterations`) and the wedge's. While the insertion loop sees the
peg stalling (the jam's condition held for `STALL_TIME_S`: `sim.guards.JamWatch.stalling`) the
periods start no coarser than `stall_halvings` (`hold`). Its default is 0 (off): with the
contact's stiffness the same at every step, the coarse step decides the measured stalls as the
fine reference does (docs/robustness.md). While the coarse step's contact was stiffer it did
not (robustness draw 7 at r/h 1 jammed at 0.5 ms and inserted at 0.25-0.0625 ms) and the hold
was 3 (62.5 us).

What the finest step leaves deeper than the limit is not always unresolved: a contact at rest
under its load is the converged contact at that load. A wedge carries more than the push:
robustness draw 69 holds 106-114 N on its deepest point, a tilted peg of the jam study 1,300 N
over ten points against a 100 N push (up to 210 N on one: 3.6 um deep, its F / k_n within 1 %;
docs/jamming.md). MuJoCo's soft contact tells such a rest row by row: its normal force obeys
R f = a_ref - a (MuJoCo's documentation, "Computation", the force relation), a_ref = -B v - K' r
being the reference acceleration of its spring and damper, a the constrained acceleration, R
the regulariser; at rest (v = 0, a = 0) R f is the spring's part of a_ref alone. A contact is
*settled* when its acceleration and its damping term are each within `SETTLED_TOLERANCE` of
that spring's part (`settled`). A pressed peg landing after a free step is not (measured at
the tight fit's landings, 2-21 um deep: the acceleration or the damping term is 1.4-2 times
the spring's part; at the jam study's wedge each within 0.01). A period whose contacts beyond
the limit are all settled is counted `loaded`, not unresolved; without `trip_settled` it is a
calm period like any other. Only an elliptic cone gives a contact's normal force on one row
(`ErrorControlConfig.loads_at_rest`); with a pyramidal cone a contact beyond the limit at the
finest step is unresolved.

The contact's time constant follows the step (2 of its steps, `ContactConfig.timeconst_s`
None; `cell.pairs.ContactAtStep`): a refined period is stepped as a run at that step would
step it uniformly, bit for bit (tests/cell/test_error_control.py). With the coarse step's
time constant kept, a peg meeting a wall at 13 mm/s sank 3.3 um at every finer step (the
contact answered in 1 ms), where a uniform 0.0625 ms run keeps it within 0.5 um.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

TRIP_M = 2e-6  # the converged contact's penetration at 300 N of side load (module docstring)
LIMIT_M = 3.5e-6  # the converged contact's equilibrium under 200 N on one point (docstring)
# 0.5 ms -> 15.6 us; at 3 halvings (0.0625 ms) 3 of 600 robustness runs kept periods 2.3-2.5 um
# deep, each resolved at 5 (1.7-1.8 um; docs/robustness.md; measured against the 2 um limit of
# then, which is now the trip)
MAX_HALVINGS = 5
RELAX_PERIODS = 8  # periods in a row that did not trip before the step is doubled (chosen)
# A stalled peg's periods start at this level at least (`ErrorControl.hold`). 0 (chosen): with
# the contact's stiffness the same at every step (`cell.row_factor`), the stalls of the
# robustness benchmark's reference sample and the jam study's draws whose status the coarse step
# might decide otherwise take the fine reference's status at the coarse step (docs/robustness.md,
# fifth session). It was 3 (62.5 us) while the coarse step's contact was 4.6 times stiffer: draw
# 7 at r/h 1 jammed at 0.5 ms and inserted at 0.25-0.0625 ms.
STALL_HALVINGS = 0
# Whether a contact deeper than the trip but settled at its load trips (`too_deep`). False
# (chosen, on the same measurements): a settled contact is the converged contact at its load at
# every step (on lateral rows: module docstring); tripping on it stepped wedges and side loads
# above 114 N on one point at 15.6 us.
TRIP_SETTLED = False
# A contact is settled when its acceleration and its damping are each within this share of its
# spring's reference acceleration (chosen: one of them is 1.4-2 times it on the tight fit's
# landings, each within 0.01 of it on the jam study's wedge; module docstring).
SETTLED_TOLERANCE = 0.2


@dataclass(frozen=True, kw_only=True)
class ErrorControlConfig:
    """How the step is controlled (module docstring; the scenario's `run.error_*` keys).

    Attributes:
        trip_m: a contact deeper than this at a chunk's end, and not settled at its load (unless
            `trip_settled`), refines the period.
        limit_m: a period deeper than this at its finest step is unresolved.
        max_halvings: how many times the step may be halved.
        relax_periods: periods in a row that did not trip before the step is doubled again.
        stall_halvings: the level a stalled peg's periods start at, at least (`hold`; 0:
            a stall is stepped as any other period).
        loads_at_rest: whether a contact the finest step leaves beyond the limit at rest
            under its load is the converged contact (`loaded`) rather than unresolved (module
            docstring; MuJoCo's elliptic cone, the cell's default: True).
        trip_settled: whether a contact deeper than the trip refines the period even when it
            is settled at its load (`settled`; False: only an unsettled one does, with
            `loads_at_rest`).
    """

    trip_m: float = TRIP_M
    limit_m: float = LIMIT_M
    max_halvings: int = MAX_HALVINGS
    relax_periods: int = RELAX_PERIODS
    stall_halvings: int = STALL_HALVINGS
    loads_at_rest: bool = True
    trip_settled: bool = TRIP_SETTLED

    def __post_init__(self) -> None:
        if not 0 < self.trip_m <= self.limit_m:
            raise ValueError(
                f"the trip ({self.trip_m:g} m) must lie in (0, the limit {self.limit_m:g} m]: "
                "a period ending beyond the limit below the finest step must trip"
            )


@dataclass(kw_only=True)
class ErrorControl:
    """One run's error control: its present level and the record of its refinements.

    Attributes:
        config: the trip and the limits.
        level: the halvings the next period starts at.
        periods_at: periods stepped, per level (index 0: the coarse step), those kept at a
            finer level after a trip (the hysteresis) included.
        tripped: periods that tripped and were stepped again at a finer step.
        depths_mm: the tip's depth at the end of each period that tripped.
        unresolved: periods still deeper than the limit at the finest step.
        stalled: periods the insertion loop saw stalling (`hold`).
        loaded: periods that ended with a contact deeper than the limit, settled at its load.
    """

    config: ErrorControlConfig = field(default_factory=ErrorControlConfig)
    level: int = 0
    periods_at: list[int] = field(default_factory=list)
    tripped: int = 0
    depths_mm: list[float] = field(default_factory=list)
    unresolved: int = 0
    stalled: int = 0
    loaded: int = 0
    _floor: int = 0
    _calm: int = 0

    def __post_init__(self) -> None:
        self.periods_at = [0] * (self.config.max_halvings + 1)

    @property
    def max_halvings(self) -> int:
        return self.config.max_halvings

    def too_deep(self, data: mujoco.MjData) -> bool:
        """Whether a contact of `data` is deeper than the trip (and, unless
        `ErrorControlConfig.trip_settled`, not settled at its load)."""
        config = self.config
        if deepest_m(data) <= config.trip_m:
            return False
        if config.trip_settled or not config.loads_at_rest:
            return True
        return self._unsettled(data, config.trip_m)

    def _unsettled(self, data: mujoco.MjData, depth_m: float) -> bool:
        """Whether `data` has a contact deeper than `depth_m` that is not settled at rest under
        its load (module docstring)."""
        if not data.ncon:
            return False
        contact = data.contact
        deep = contact.includemargin - contact.dist > depth_m
        if not deep.any():
            return False
        if not self.config.loads_at_rest:
            return True
        return not settled(data, contact.efc_address[deep]).all()

    def hold(self, stalled: bool) -> None:
        """Set the level's floor from the insertion loop's stall flag (`JamWatch.stalling`):
        while `stalled`, the next periods start at min(`stall_halvings`, `max_halvings`) at
        least and do not relax below it; `stalled` counts the periods the loop saw stalling
        (with `stall_halvings` 0 too: a diagnostic). A changed floor restarts the count of
        calm periods."""
        floor = min(self.config.stall_halvings, self.max_halvings) if stalled else 0
        self.stalled += int(stalled)
        if floor != self._floor:
            self._floor, self._calm = floor, 0
        if self.level < floor:
            self.level = floor

    def after_period(
        self, level: int, depth_m: float, data: mujoco.MjData, *, tripped: bool
    ) -> None:
        """Record a period stepped at `level` (`tripped`: stepped again, finer, after a trip)
        and set the level of the next."""
        self.periods_at[level] += 1
        if tripped:
            self.tripped += 1
            self.depths_mm.append(1e3 * depth_m)
        # At the finest step a contact within the limit is the converged one (a wedge's point
        # at 110 N sits 2.0 um deep at every step): a calm period, though deeper than the trip;
        # beyond the limit it is unresolved, unless at rest under its load (`loaded`, a wedge's
        # converged contact). A coarser period ends beyond the limit only if its contacts
        # there are settled (an unsettled one trips: trip <= limit), so it is loaded. With
        # `trip_settled` neither is calm: the wedge keeps the finest step; without it a loaded
        # period is calm, as its step did not trip.
        deep = deepest_m(data) > self.config.limit_m
        finest = level == self.max_halvings
        unresolved = deep and finest and self._unsettled(data, self.config.limit_m)
        loaded = deep and not unresolved
        self.unresolved += unresolved
        self.loaded += loaded
        held = unresolved or (loaded and self.config.trip_settled)
        if level > self.level or held:
            self.level, self._calm = level, 0
        elif self.level > self._floor:
            self._calm += 1
            if self._calm >= self.config.relax_periods:
                self.level, self._calm = self.level - 1, 0

    def summary(self) -> dict[str, object]:
        """What a run's summary says of the refinements."""
        depths = self.depths_mm
        return {
            "refined_periods": sum(self.periods_at[1:]),
            "tripped_periods": self.tripped,
            "periods_by_halvings": self.periods_at,
            "refined_depth_range_mm": [min(depths), max(depths)] if depths else None,
            "unresolved_periods": self.unresolved,
            "stalled_periods": self.stalled,
            "loaded_periods": self.loaded,
        }


def deepest_m(data: mujoco.MjData) -> float:
    """The penetration of `data`'s deepest contact (0 without contact)."""
    if not data.ncon:
        return 0.0
    contact = data.contact
    return float((contact.includemargin - contact.dist).max())


def settled(data: mujoco.MjData, rows: np.ndarray) -> np.ndarray:
    """Whether contacts are at rest under their loads (module docstring).

    Args:
        data: the state, its constraint rows as its last step computed them.
        rows: the contacts' normal rows (their `efc_address`; -1: not in the solver, never
            settled).

    Returns:
        Per contact, whether its constrained acceleration a = a_ref - R f and its damping term
        B v are each within `SETTLED_TOLERANCE` of its spring's part of the reference
        acceleration, a_ref + B v, which must push (> 0).
    """
    active = rows >= 0
    if not active.any():
        return active
    rows = np.where(active, rows, 0)
    damping = data.efc_KBIP[rows, 1] * data.efc_vel[rows]
    spring = data.efc_aref[rows] + damping
    acceleration = data.efc_aref[rows] - data.efc_R[rows] * data.efc_force[rows]
    bound = SETTLED_TOLERANCE * spring
    at_rest: np.ndarray = (
        active & (spring > 0) & (np.abs(acceleration) <= bound) & (np.abs(damping) <= bound)
    )
    return at_rest
