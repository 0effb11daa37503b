"""What ends a run early: the guards of the insertion loop.

- a MuJoCo warning or a non-finite state ("aborted"): `cell.stepping.health_check`, checked as
  the loop steps;
- `JointLimits`: a set-point outside the joint limits ("aborted");
- protective stop: a wrench component at the sensor's range (the reader's `saturated` flag);
- `JamWatch`: no depth progress for `jam_time_s` (slower than `jam_speed_fraction` of v_a)
  while F_z holds near F_ref ("jammed"); the same for `STALL_TIME_S` is a stall, which the
  step's error control steps finer (`cell.error_control.ErrorControl.hold`).
"""

from __future__ import annotations

import numpy as np


class JointLimits:
    """Joint set-point limits and speed limits of an arm, per control period."""

    def __init__(
        self,
        lower_rad: np.ndarray,
        upper_rad: np.ndarray,
        speed_rad_s: np.ndarray | list[float],
        period_s: float,
    ) -> None:
        self.mid = 0.5 * (upper_rad + lower_rad)
        self.half_range = 0.5 * (upper_rad - lower_rad)
        # Plain floats: `scale_floats` and `inside` run every control period.
        self._mid, self._half_range = self.mid.tolist(), self.half_range.tolist()
        self._inv_max_dq = (1.0 / (np.asarray(speed_rad_s) * period_s)).tolist()

    def scale_floats(self, dq: list[float]) -> list[float]:
        """`dq` slowed down as a whole so that no joint exceeds its speed limit: divided by
        max_i |dq_i| / (speed_i T) when that is above 1 (plain floats, as numpy's max: a NaN
        in `dq` leaves it unscaled)."""
        inv = self._inv_max_dq
        ratios = [abs(dq[i]) * inv[i] for i in range(len(dq))]
        over = max(ratios)
        if over > 1.0 and sum(ratios) == sum(ratios):  # (a NaN: no scaling)
            return [d / over for d in dq]
        return dq

    def inside(self, q_sp: list[float]) -> bool:
        """Whether every set-point of `q_sp` is within its limits (`violation` is "")."""
        mid, half = self._mid, self._half_range
        return not any(abs(q_sp[i] - mid[i]) > half[i] for i in range(len(q_sp)))

    def violation(self, q_sp: np.ndarray, time_s: float) -> str:
        """Why `q_sp` is outside the limits ("" if it is inside)."""
        if (np.abs(q_sp - self.mid) > self.half_range).any():
            j = int(np.argmax(np.abs(q_sp - self.mid) - self.half_range))
            return f"joint {j + 1} set-point left its limits at t = {time_s:.3f} s"
        return ""


STALL_TIME_S = 0.25  # an eighth of the default jam time: the rest is decided finer (chosen)


class JamWatch:
    """A peg is jammed when it has advanced less than `jam_speed_fraction` v_a `jam_time_s`
    over the last `jam_time_s` while F_z is beyond 0.9 F_ref,z; it is stalling when the same
    holds over the last `STALL_TIME_S` (at most `jam_time_s`)."""

    def __init__(
        self,
        *,
        jam_time_s: float,
        jam_speed_fraction: float,
        speed_m_s: float,
        period_s: float,
        fz_ref_n: float,
    ) -> None:
        self.jam_time_s = jam_time_s
        self.rows = max(1, int(round(jam_time_s / period_s)))
        self.progress_mm = 1e3 * jam_speed_fraction * speed_m_s * jam_time_s
        self.fz_limit_n = 0.9 * fz_ref_n
        stall_s = min(STALL_TIME_S, jam_time_s)
        self.stall_rows = max(1, int(round(stall_s / period_s)))
        self.stall_progress_mm = 1e3 * jam_speed_fraction * speed_m_s * stall_s

    def reason(self, k: int, depth_mm: np.ndarray, fz_n: float) -> str:
        """Why period `k` (depths so far in `depth_mm`) is a jam ("" if it is not)."""
        if self._held(k, depth_mm, fz_n, self.rows, self.progress_mm):
            return (
                f"no depth progress for {self.jam_time_s:g} s at {depth_mm[k]:.2f} mm "
                f"with F_z = {fz_n:.1f} N"
            )
        return ""

    def stalling(self, k: int, depth_mm: np.ndarray, fz_n: float) -> bool:
        """Whether the peg at period `k` is stalling (the class docstring)."""
        return self._held(k, depth_mm, fz_n, self.stall_rows, self.stall_progress_mm)

    def _held(
        self, k: int, depth_mm: np.ndarray, fz_n: float, rows: int, progress_mm: float
    ) -> bool:
        """Whether F_z at period `k` is beyond 0.9 F_ref,z and the depth gained less than
        `progress_mm` over the last `rows` periods."""
        return bool(
            k >= rows and fz_n <= self.fz_limit_n and depth_mm[k] - depth_mm[k - rows] < progress_mm
        )
