"""How a simulated run is compared with a measured log: the wrench averaged over depth bins
(`depth_bins`), each channel weighted by the log's own noise (`channel_noise`), and the
parameter intervals those residuals give (`intervals`: a least-squares covariance robust to
residuals correlated along the depth, Newey and West 1987).

Comparing bin means, not samples: a simulated and a real insertion do not slip at the same
instants (stick-slip, the screw's reversals), but they must agree on the wrench over each
depth interval; bin means also average the sensor's noise and quantisation out. What the
model can not repeat from run to run weights the residuals (`seed_scatter`) and widens the
intervals (`nuisance_columns`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

CHANNELS = ("fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm")
# The floor of a channel's noise (N, N m): a noiseless log (a simulation's) would give a
# channel an infinite weight. The sensor's quantisation step over sqrt(12) (docs/cell_parameters.md:
# 0.032 N and 0.0029 N m).
NOISE_FLOOR = np.array([0.032, 0.032, 0.032, 0.0029, 0.0029, 0.0029]) / np.sqrt(12.0)
# A key whose 95 % interval covers more than this fraction of its bounds is "not determined".
UNDETERMINED_FRACTION = 0.5


def bin_edges(window_mm: tuple[float, float], bin_mm: float) -> np.ndarray:
    """Edges of the depth bins over the window (the last bin ends at the window's end)."""
    lo, hi = window_mm
    count = max(1, int(round((hi - lo) / bin_mm)))
    return np.linspace(lo, hi, count + 1)


def depth_bins(
    depth_mm: np.ndarray, wrench: np.ndarray, edges: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Mean wrench (bins x 6) and sample count of each depth bin; a bin with no sample is NaN.

    The depth is taken as its running maximum: a peg backed off by the compliance is still at
    the depth it reached.
    """
    depth = np.maximum.accumulate(np.asarray(depth_mm, dtype=float))
    which = np.searchsorted(edges, depth, side="right") - 1
    inside = (which >= 0) & (which < len(edges) - 1)
    counts = np.bincount(which[inside], minlength=len(edges) - 1).astype(float)
    sums = np.zeros((len(edges) - 1, 6))
    np.add.at(sums, which[inside], wrench[inside])
    with np.errstate(invalid="ignore", divide="ignore"):
        means = sums / counts[:, None]
    return means, counts


# The free-space bin (`free_space_span`): the log's samples before the tip reaches the hole's
# mouth, where the reading is the sensor's zero (a bias key is then measured, not inferred
# through the contact: measured, a four-log fit of the z bias without it stopped at 2.5 N for a
# hidden 0.5, friction 4 % low). CHOSEN: the bin ends 0.25 mm above the mouth, or above the
# first force departing from the first samples' median by 10x the noise or 0.5 N if that comes
# first; it needs at least 20 samples.
CONTACT_NOISE_FACTOR = 10.0
CONTACT_FORCE_N = 0.5
FREE_MARGIN_MM = 0.25
MIN_FREE_SAMPLES = 20


def free_space_span(
    depth_mm: np.ndarray, wrench: np.ndarray, mouth_mm: float
) -> tuple[float, float] | None:
    """The depth span of a log's free-space approach, or None if it has fewer than
    `MIN_FREE_SAMPLES` samples.

    Args:
        depth_mm: the log's depth (below the chamfer's bottom).
        wrench: its wrench (samples x 6).
        mouth_mm: how far the hole's mouth sits above depth 0 (the chamfer's depth).
    """
    depth = np.maximum.accumulate(np.asarray(depth_mm, dtype=float))
    if len(depth) <= MIN_FREE_SAMPLES:
        return None
    _, touching = departures(wrench, at_start=True)
    end = -mouth_mm - FREE_MARGIN_MM
    if touching.any():
        end = min(end, float(depth[int(np.argmax(touching))]) - FREE_MARGIN_MM)
    if int(np.sum(depth < end)) < MIN_FREE_SAMPLES:
        return None
    return float(depth[0]), float(end)


def departures(wrench: np.ndarray, *, at_start: bool) -> tuple[np.ndarray, np.ndarray]:
    """The reading a log's forces depart from, and which samples depart from it: by more than
    `CONTACT_FORCE_N` or `CONTACT_NOISE_FACTOR` times the noise (the force's norm).

    Args:
        wrench: the log's wrench (samples x 6).
        at_start: the reading is the median of the first `MIN_FREE_SAMPLES` samples' forces
            (a log that starts in free space); else zero (the sensor tared).

    Returns:
        The reading (3 forces, N), and per sample whether it departs (a contact).
    """
    wrench = np.asarray(wrench, dtype=float)
    force = wrench[:, :3]
    start = np.median(force[:MIN_FREE_SAMPLES], axis=0) if at_start else np.zeros(3)
    threshold = max(CONTACT_FORCE_N, CONTACT_NOISE_FACTOR * channel_noise(wrench)[:3].max())
    return start, np.linalg.norm(force - start, axis=1) > threshold


def bins_with_free_space(
    depth_mm: np.ndarray,
    wrench: np.ndarray,
    edges: np.ndarray,
    free_mm: tuple[float, float] | None,
) -> tuple[np.ndarray, np.ndarray]:
    """`depth_bins`, with the mean and count of the samples in `free_mm` (the free-space span)
    as a first row when it is given."""
    means, counts = depth_bins(depth_mm, wrench, edges)
    if free_mm is None:
        return means, counts
    depth = np.maximum.accumulate(np.asarray(depth_mm, dtype=float))
    inside = depth < free_mm[1]
    count = float(inside.sum())
    with np.errstate(invalid="ignore"):
        free = np.asarray(wrench, dtype=float)[inside].mean(axis=0) if count else np.full(6, np.nan)
    return np.vstack([free, means]), np.concatenate([[count], counts])


def channel_noise(wrench: np.ndarray) -> np.ndarray:
    """Each channel's sample-to-sample noise: the median absolute first difference, as a
    standard deviation (1.4826 / sqrt 2 of it, robust to the wrench's steps), floored at the
    quantisation (`NOISE_FLOOR`)."""
    diffs = np.abs(np.diff(wrench, axis=0))
    sd = 1.4826 * np.median(diffs, axis=0) / np.sqrt(2.0)
    return np.maximum(sd, NOISE_FLOOR)


@dataclass(frozen=True)
class Intervals:
    """What the residuals at the optimum say of the parameters (the fit's scale: file units).

    Attributes:
        covariance: parameters x parameters.
        half_width: the 95 % interval's half-width of each parameter.
        correlation: the covariance normalised (NaN where a variance is infinite or zero).
    """

    covariance: np.ndarray
    half_width: np.ndarray
    correlation: np.ndarray


def intervals(
    jacobian: np.ndarray,
    residual: np.ndarray,
    sequences: list[np.ndarray],
    nuisance: np.ndarray | None = None,
) -> Intervals:
    """The least-squares covariance at the optimum with a heteroscedasticity- and
    autocorrelation-consistent middle (Newey and West 1987, Bartlett weights):
    ``C = H^-1 Omega H^-1 * m / (m - p)``, ``H = J^T J``, ``Omega = sum over lags l <= L of
    w_l (G_l + G_l^T)`` within each sequence (a log's channel along the depth), where
    ``G_l = sum_t g_t g_(t-l)^T``, ``g_t = J_t r_t``. Residuals that are white with unit
    variance give ``H^-1``; the model's misfit, correlated from bin to bin, widens it.

    Args:
        jacobian: d residual / d parameter (m x p), the parameters in file units.
        residual: the weighted residuals at the optimum (m,).
        sequences: index arrays into the residual, one per log and channel, in depth order.
        nuisance: residual columns (m x q) of effects the fit does not estimate, each scaled to
            one standard deviation (a log's zero offset, its drift): their shift of the
            least-squares solution, ``G G^T`` with ``G = H^-1 J^T B``, is added (a constant
            offset over a whole log is a correlation no lag window sees). The 95 % t then
            has the Welch-Satterthwaite degrees of freedom of the two variances' sum (the
            columns' count less one for theirs).
    """
    m, p = jacobian.shape
    g = jacobian * residual[:, None]
    omega = np.zeros((p, p))
    for seq in sequences:
        gs = g[seq]
        lags = int(np.ceil(np.sqrt(len(seq))))  # CHOSEN: sqrt(n) lags (tests: coverage)
        omega += gs.T @ gs
        for lag in range(1, min(lags, len(seq) - 1) + 1):
            weight = 1.0 - lag / (lags + 1.0)
            cross = gs[lag:].T @ gs[:-lag]
            omega += weight * (cross + cross.T)
    h_inv = np.linalg.pinv(jacobian.T @ jacobian, rcond=1e-12, hermitian=True)
    covariance = h_inv @ omega @ h_inv * m / max(m - p, 1)
    residual_variance = np.diag(covariance).copy()
    dof = np.full(p, float(max(m - p, 1)))
    if nuisance is not None and nuisance.size:
        shift = h_inv @ jacobian.T @ nuisance
        covariance = covariance + shift @ shift.T
        dof = _satterthwaite(
            residual_variance, float(max(m - p, 1)), np.sum(shift**2, axis=1), nuisance.shape[1] - 1
        )
    # A direction the residuals do not see has no information: an unbounded interval.
    variance = np.diag(covariance).copy()
    blind = _blind(jacobian)
    variance[blind] = np.inf
    covariance[blind, :] = np.nan  # (no information: not the pseudo-inverse's zero)
    covariance[:, blind] = np.nan
    covariance[blind, blind] = np.inf
    t = stats.t.ppf(0.975, dof)
    half = t * np.sqrt(np.maximum(variance, 0.0))
    sd = np.sqrt(np.maximum(variance, 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        correlation = covariance / np.outer(sd, sd)
    correlation[~np.isfinite(correlation)] = np.nan
    return Intervals(covariance=covariance, half_width=half, correlation=correlation)


def _satterthwaite(a: np.ndarray, dof_a: float, b: np.ndarray, dof_b: int) -> np.ndarray:
    """The degrees of freedom of the variance sum a + b, a estimated with `dof_a` and b with
    `dof_b` (Welch-Satterthwaite): the nuisance's few runs (3 degrees of freedom from 4) make
    the interval's t wider than the residuals' hundreds would."""
    with np.errstate(invalid="ignore", divide="ignore"):
        dof = (a + b) ** 2 / (a**2 / dof_a + b**2 / max(dof_b, 1))
    return np.where(np.isfinite(dof) & (dof > 0), dof, dof_a)


def _blind(jacobian: np.ndarray) -> np.ndarray:
    """Parameters whose column is numerically zero against the largest (relative 1e-9)."""
    norms = np.linalg.norm(jacobian, axis=0)
    return norms <= 1e-9 * max(float(norms.max(initial=0.0)), 1e-300)


def seed_scatter(runs: list[list[np.ndarray]]) -> list[np.ndarray]:
    """Per log, the standard deviation of each bin mean over runs that differ only in their
    seed (`runs`: per run, per log, bins x 6).

    A screw insertion's stick-slip events fall at other depths from seed to seed (a bin's F_z
    moves by up to 10 N at r/h 1), a linear one's by ~0.01 N. A residual is weighted by this
    scatter and the log's noise together: the fit does not chase what the model itself can not
    repeat, and its cost is smooth enough to difference. (Measured on a linear log: the
    sensor's drawn zero and drift move a bin in contact by up to 0.2 N through the loop, more
    than the 0.03 N zero itself: a torque zero makes Eq. 41 tilt the peg.)
    """
    per_log = zip(*runs, strict=True)
    return [np.std(np.stack(bins), axis=0, ddof=1) for bins in per_log]


def nuisance_columns(runs: list[list[np.ndarray]], weights: list[np.ndarray]) -> np.ndarray:
    """Runs of one point with other seeds as residual columns (`intervals`' nuisance): each
    run's weighted deviation from their mean over sqrt(runs - 1), so that the columns' outer
    product estimates the covariance of a run's residual from what the fit does not estimate
    (a sensor's zero and drift, where stick-slip falls).

    Args:
        runs: per run, per log, the bin means (bins x 6).
        weights: per log, the residuals' weights (bins x 6).
    """
    per_log = [np.stack(bins) for bins in zip(*runs, strict=True)]  # runs x bins x 6, per log
    columns = [
        np.concatenate(
            [
                ((sims[k] - sims.mean(axis=0)) * w).ravel()
                for sims, w in zip(per_log, weights, strict=True)
            ]
        )
        for k in range(len(runs))
    ]
    return np.stack(columns, axis=1) / np.sqrt(max(len(runs) - 1, 1))
