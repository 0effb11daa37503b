"""The wrist force/torque sensor: configuration and the reader that turns MuJoCo's raw
`<force>`/`<torque>` readings into the environment's wrench on the peg.

Frames and signs (the one place they are defined):
- MuJoCo's force/torque sensors sit at site ``ft_site`` on the peg body, at the sensor's tool-side
  face, and read the wrench of the parent (sensor housing) on the child (peg and everything
  below it), in the site frame, moments about the site origin.
- At rest with no contact that raw reading is minus the tool's weight wrench. The reader tares
  it with a tool-load model (mass, COM) in the current orientation, so
  ``wrench_env = -(raw - raw_expected_at_rest)`` is the wrench the environment applies to the
  peg (inertial forces of the tool are not compensated: a real sensor cannot see them either).
- The result is given in the tool frame (origin at the nominal peg tip, z = insertion
  direction), moments about a chosen point of that frame (the tip by default): friction against
  insertion gives F_z < 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from screwbench.units import check_bounds, derived, param

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, kw_only=True)
class SensorConfig:
    """A 6-axis wrist F/T sensor, the scenario section `sensor` (the paper's "ABB Sensor 165":
    165 N, 15 N m, ~0.9 kg, 33 mm).

    The defaults are an ABB/ATI-class sensor read by the robot controller
    (docs/cell_parameters.md has every source): a new sample every 4 ms (the IRC5's 4.032 ms
    cycle reads a 7 kHz stream), 4 ms old (0.3 ms in the sensor, a cycle on the way), quantised
    to full scale / 5200 (a Gamma's range-to-resolution ratio: 0.032 N, 0.0029 N m), a zero
    left after the tare of one step (drawn per run), and a drift of ~0.06 N over a 30 s run
    (drawn per run). `ideal()` is a sensor that reads the true wrench (a cell's probes).

    Attributes:
        mass_kg: housing mass between flange and tool.
        thickness_m: housing thickness along the flange normal.
        force_range_n: saturation of each force channel.
        torque_range_nm: saturation of each torque channel.
        force_noise_n: Gaussian noise per force channel (0 = off).
        torque_noise_nm: Gaussian noise per torque channel (0 = off).
        cutoff_hz: first-order low-pass cutoff (None = unfiltered).
        bias_n, bias_nm: a zero offset added to the raw reading (site frame) that the
            controller does not know about.
        tool_mass_error_kg: error of the tool-load model used for the tare (0 = exact).
        sample_rate_hz: how often the controller gets a new sample (sample-and-hold; MuJoCo's
            sensor `interval`); None: every physics step. Sampled at the physics steps, so rates
            above 1 / timestep act as every step.
        latency_s: age of the sample the controller gets (MuJoCo's sensor `delay`).
        force_lsb_n, torque_lsb_nm: quantisation step of the reading (0 = off).
        bias_sd_n, bias_sd_nm: standard deviation of the zero offset left after the tare, drawn
            per run (per channel).
        drift_sd_n_s, drift_sd_nm_s: standard deviation of a slow linear drift of the zero,
            drawn per run (per channel), N/s and N m/s.
        seed: the noise generator's seed (bias and drift draw from their own stream of it);
            set from `run.seed`, not a file key.

    Bounds (generous, finite): a housing up to 10 kg and 200 mm, ranges up to 100 kN and
    10 kN m (the largest six-axis sensors), filter and sample rates up to 100 kHz, a latency up
    to 1 s; noise, quantisation, bias and drift up to the paper's sensor's whole range (1 kN,
    100 N m for a set bias), a tare's mass error up to +-10 kg (the arm's payload is 5-7 kg).
    """

    mass_kg: float = param(0.9, "kg", gt=0, le=10)
    thickness_m: float = param(33.0, "mm", gt=0, le=200)
    force_range_n: float = param(165.0, "N", gt=0, le=1e5)
    torque_range_nm: float = param(15.0, "N m", gt=0, le=1e4)
    force_noise_n: float = param(0.0, "N", ge=0, le=100)
    torque_noise_nm: float = param(0.0, "N m", ge=0, le=10)
    cutoff_hz: float | None = param(None, "Hz", gt=0, le=1e5)
    bias_n: Vec3 = param((0.0, 0.0, 0.0), "N", ge=-1000, le=1000)
    bias_nm: Vec3 = param((0.0, 0.0, 0.0), "N m", ge=-100, le=100)
    tool_mass_error_kg: float = param(0.0, "kg", ge=-10, le=10)
    sample_rate_hz: float | None = param(250.0, "Hz", gt=0, le=1e5)
    latency_s: float = param(4.0, "ms", ge=0, le=1000)
    force_lsb_n: float = param(0.032, "N", ge=0, le=10)
    torque_lsb_nm: float = param(0.0029, "N m", ge=0, le=1)
    bias_sd_n: float = param(0.03, "N", ge=0, le=100)
    bias_sd_nm: float = param(0.003, "N m", ge=0, le=10)
    drift_sd_n_s: float = param(0.002, "N/s", ge=0, le=10)
    drift_sd_nm_s: float = param(1e-4, "N m/s", ge=0, le=1)
    seed: int = derived(0)

    @classmethod
    def ideal(cls, **changes: Any) -> SensorConfig:
        """A sensor that reads the true wrench every step: no sampling, latency, quantisation,
        bias or drift (plus `changes`)."""
        fields: dict[str, Any] = dict(
            sample_rate_hz=None,
            latency_s=0.0,
            force_lsb_n=0.0,
            torque_lsb_nm=0.0,
            bias_sd_n=0.0,
            bias_sd_nm=0.0,
            drift_sd_n_s=0.0,
            drift_sd_nm_s=0.0,
        )
        return cls(**(fields | changes))

    @property
    def bias(self) -> np.ndarray:
        """The set zero offset (F_x, F_y, F_z, M_x, M_y, M_z), site frame."""
        return np.array([*self.bias_n, *self.bias_nm], dtype=float)

    def validate(self, prefix: str = "sensor") -> None:
        """Raise `ConfigError` naming the first out-of-range field."""
        check_bounds(self, prefix)


class WrenchReader:
    """Raw sensor readings -> environment wrench on the peg in the tool frame.

    Pipeline per sample (sampling and latency are MuJoCo's sensor `interval` and `delay`, set
    by the cell): raw + bias (the set one, the per-run draw, the drift since the start) + noise
    -> saturation at the range -> quantisation -> first-order low-pass -> tool-load tare -> sign
    flip (environment on peg) -> tool frame, moments about `point`.

    Args:
        config: the sensor.
        tool_mass_kg: mass hanging below the sensor site (the peg), as the tare model knows it.
        tool_com_site_m: its centre of mass in the site frame.
        T_site_tool: 4x4 pose of the tool frame in the site frame.
        sample_period_s: time between `read` calls (for the low-pass filter).
        gravity_world: gravity vector (m/s^2).
        point_tool_m: point (tool frame) about which moments are returned; default the tip.
    """

    def __init__(
        self,
        config: SensorConfig,
        tool_mass_kg: float,
        tool_com_site_m: np.ndarray,
        T_site_tool: np.ndarray,
        sample_period_s: float,
        gravity_world: np.ndarray,
        point_tool_m: np.ndarray | None = None,
    ) -> None:
        config.validate()
        self.config = config
        self.tool_mass_kg = tool_mass_kg + config.tool_mass_error_kg
        self.tool_com_site_m = np.asarray(tool_com_site_m, float)
        self.R_site_tool = np.asarray(T_site_tool, float)[:3, :3]
        point = np.zeros(3) if point_tool_m is None else np.asarray(point_tool_m, float)
        # The moment point in the site frame.
        self.point_site_m = np.asarray(T_site_tool, float)[:3, 3] + self.R_site_tool @ point
        self.gravity_world = np.asarray(gravity_world, float)
        self.weight_world = self.tool_mass_kg * self.gravity_world
        # Linear maps of the pipeline after the filter (see `read`):
        #   rest reading of the tool load  = C w,  C = [-I; -[c]x], w = weight in site frame,
        #   environment wrench at the point = A (reading - rest)  (`raw_to_tool`).
        self.A = raw_to_tool(T_site_tool, point)
        C = np.vstack([-np.eye(3), -_skew(self.tool_com_site_m)])
        self.AC = self.A @ C
        self.range = np.r_[np.full(3, config.force_range_n), np.full(3, config.torque_range_nm)]
        self.lsb = np.r_[np.full(3, config.force_lsb_n), np.full(3, config.torque_lsb_nm)]
        self.has_lsb = bool(self.lsb.any())
        self._quantised = (self.lsb > 0).tolist()  # a channel of step 0 is read as it is
        self.lsb[self.lsb == 0] = 1.0  # (a channel without quantisation is not divided)
        self.noise_std = np.r_[np.full(3, config.force_noise_n), np.full(3, config.torque_noise_nm)]
        self.has_noise = bool(self.noise_std.any())
        self._range, self._lsb = self.range.tolist(), self.lsb.tolist()
        self._noise_std = self.noise_std.tolist()
        # counts within 2^50: the float trick rounds them, else Python's round (same result)
        self._round = _round_half_even if np.all(self.range / self.lsb < 2.0**50) else _round0
        if config.cutoff_hz is None:
            self.alpha = 1.0
        else:
            tau = 1.0 / (2.0 * np.pi * config.cutoff_hz)
            self.alpha = sample_period_s / (tau + sample_period_s)
        self.reset()

    def reset(self) -> None:
        """Restart the noise generator, the per-run bias and drift draw and the filter state."""
        c = self.config
        self.rng = np.random.default_rng(c.seed)
        zero = np.random.default_rng([c.seed, 0xB1A5])  # apart from the noise and the fixture
        sd = np.r_[np.full(3, c.bias_sd_n), np.full(3, c.bias_sd_nm)]
        rate = np.r_[np.full(3, c.drift_sd_n_s), np.full(3, c.drift_sd_nm_s)]
        self.bias = c.bias + zero.normal(0.0, 1.0, 6) * sd
        self.drift = zero.normal(0.0, 1.0, 6) * rate
        self.has_bias = bool(self.bias.any() or self.drift.any())
        self._bias, self._drift = self.bias.tolist(), self.drift.tolist()
        self._noise: list[list[float]] = []  # drawn ahead, taken from the end (`_next_noise`)
        self.filtered = np.zeros(6)  # the filter's state (valid after the first read)
        self._filtered: list[float] | None = None
        self.saturated = False

    def read(
        self,
        force_site_raw: np.ndarray,
        torque_site_raw: np.ndarray,
        R_world_site: np.ndarray,
    ) -> np.ndarray:
        """One sample of the environment's wrench on the peg.

        Args:
            force_site_raw: MuJoCo `<force>` reading (parent on child, site frame, N).
            torque_site_raw: MuJoCo `<torque>` reading (about the site, site frame, N m).
            R_world_site: orientation of the site frame (for the tool-load tare).

        Returns:
            (F_x, F_y, F_z, M_x, M_y, M_z) of the environment on the peg, tool frame, moments
            about the chosen point (N, N m).
        """
        return self.read_raw(np.concatenate((force_site_raw, torque_site_raw)), R_world_site)

    def read_raw(
        self, raw_site: np.ndarray, R_world_site: np.ndarray, time_s: float = 0.0
    ) -> np.ndarray:
        """`read` with force and torque as one 6-vector (F_x, F_y, F_z, M_x, M_y, M_z); the
        drift of the zero is taken at `time_s` since the start of the run."""
        return np.array(self.read_floats(raw_site, R_world_site, time_s))

    def read_floats(
        self, raw_site: np.ndarray, R_world_site: np.ndarray, time_s: float = 0.0
    ) -> list[float]:
        """`read_raw` as a list of 6 floats: the reader's one implementation of its pipeline
        (`read` and `read_raw` wrap it). It runs every control period, so the per-channel steps
        are on plain floats (a numpy call on a 6-vector costs more than its arithmetic) and the
        two fixed linear maps on arrays; tests/test_float_paths.py checks it against numpy."""
        raw = raw_site.tolist()
        if self.has_bias:
            b, d = self._bias, self._drift
            raw = [raw[i] + b[i] + d[i] * time_s for i in range(6)]
        if self.has_noise:
            noise, sd = self._next_noise(), self._noise_std
            raw = [raw[i] + noise[i] * sd[i] for i in range(6)]
        top = self._range
        self.saturated = any(abs(raw[i]) > top[i] for i in range(6))
        if self.saturated:
            raw = [min(max(raw[i], -top[i]), top[i]) for i in range(6)]
        if self.has_lsb:  # the ADC's counts (after the noise: it quantises the noisy signal)
            rnd = self._round
            raw = [
                rnd(raw[i] / lsb) * lsb if quantised else raw[i]
                for i, (lsb, quantised) in enumerate(zip(self._lsb, self._quantised, strict=True))
            ]
        f = self._filtered
        if f is None or self.alpha == 1.0:
            f = raw
        else:
            a = self.alpha
            f = [f[i] + a * (raw[i] - f[i]) for i in range(6)]
        self._filtered = f
        self.filtered[:] = f
        # wrench_env = A (filtered - rest), rest = C (R_world_site^T m g): both maps are fixed.
        wrench: list[float] = (
            self.A @ self.filtered - self.AC @ (R_world_site.T @ self.weight_world)
        ).tolist()
        return wrench

    def _next_noise(self) -> list[float]:
        """The next sample's standard normal draw of each channel: the draws of
        `rng.normal(0, 1, 6)` read after read, drawn `NOISE_AHEAD` reads at a time (the
        generator's stream is the same either way; one call per read cost ~4 us)."""
        if not self._noise:
            self._noise = self.rng.normal(0.0, 1.0, (NOISE_AHEAD, 6)).tolist()[::-1]
        return self._noise.pop()


NOISE_AHEAD = 256  # sensor reads whose noise is drawn at once
_RINT = 6755399441055744.0  # 1.5 * 2^52: x + _RINT - _RINT rounds x half to even, |x| < 2^51


def _round_half_even(x: float) -> float:
    """`np.round(x)` of a float with |x| < 2^51 (or NaN), sign of zero and all: adding and
    taking away 1.5 * 2^52 leaves no bits below the unit, rounded half to even."""
    return math.copysign(x + _RINT - _RINT, x)


def _round0(x: float) -> float:
    """`np.round(x)` of any float (slower than `_round_half_even`)."""
    return round(x, 0)


def raw_to_tool(T_site_tool: np.ndarray, point_tool_m: np.ndarray | None = None) -> np.ndarray:
    """The 6x6 map A from a change of the raw reading (site frame: force, moment about the site)
    to the environment's wrench on the peg in the tool frame, moments about `point_tool_m`
    (default the tip): with F = -f and M_p = -m - p x F = -m + [p]x f about the point p (site
    frame), rotated by R^T, A = [[-R^T, 0], [R^T [p]x, -R^T]], R = R_site_tool. A bias b of
    the raw channels (`SensorConfig.bias_n`, `bias_nm`) moves the reader's wrench by A b."""
    T = np.asarray(T_site_tool, float)
    R_ts = T[:3, :3].T
    point = np.zeros(3) if point_tool_m is None else np.asarray(point_tool_m, float)
    point_site_m = T[:3, 3] + T[:3, :3] @ point
    A = np.zeros((6, 6))
    A[:3, :3] = -R_ts
    A[3:, :3] = R_ts @ _skew(point_site_m)
    A[3:, 3:] = -R_ts
    return A


def _skew(v: np.ndarray) -> np.ndarray:
    """Matrix [v]x with [v]x u = v x u."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
