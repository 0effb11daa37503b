"""How a simulated run is compared with a measured log: the wrench averaged over depth bins
(`depth_bins`), each channel weighted by the log's own noise (`channel_noise`), and the
parameter intervals those residuals give (`intervals`: a least-squares covariance robust to
residuals correlated along the depth, Newey and West 1987).

Comparing bin means, not samples: a simulated and a real insertion do not slip at the same
instants (stick-slip, the screw's reversals), but they must agree on the wrench over each
depth interval; bin means also average the sensor's noise and quantisation out.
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
            offset over a whole log is a correlation no lag window sees).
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
    if nuisance is not None and nuisance.size:
        shift = h_inv @ jacobian.T @ nuisance
        covariance = covariance + shift @ shift.T
    # A direction the residuals do not see has no information: an unbounded interval.
    variance = np.diag(covariance).copy()
    blind = _blind(jacobian)
    variance[blind] = np.inf
    t = stats.t.ppf(0.975, max(m - p, 1))
    half = t * np.sqrt(np.maximum(variance, 0.0))
    sd = np.sqrt(np.maximum(variance, 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        correlation = covariance / np.outer(sd, sd)
    correlation[~np.isfinite(correlation)] = np.nan
    return Intervals(covariance=covariance, half_width=half, correlation=correlation)


def _blind(jacobian: np.ndarray) -> np.ndarray:
    """Parameters whose column is numerically zero against the largest (relative 1e-9)."""
    norms = np.linalg.norm(jacobian, axis=0)
    return norms <= 1e-9 * max(float(norms.max(initial=0.0)), 1e-300)
