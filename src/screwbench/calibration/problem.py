"""The calibration's least-squares problem: the keys scaled to [0, 1] by their bounds, and the
residuals of a point: per log, the simulated minus the measured bin means, weighted by the
log's noise over the bin's samples and by the model's own seed scatter where the point is
(`Problem.reweight`, `residual.seed_scatter`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from screwbench.calibration.evaluator import BinMeans, Evaluator
from screwbench.calibration.keys import FitKey
from screwbench.calibration.residual import nuisance_columns, seed_scatter

# Runs of a point with other seeds, whose spread is the model's own scatter per bin (and, with
# the sensor's zero and drift drawn, the intervals' nuisance): CHOSEN, 4.
SCATTER_SEEDS = 4


class Problem:
    """The weighted residuals of the logs at scaled points.

    Args:
        keys: the fitted keys (their bounds scale them).
        evaluate: the logs' runs.
        measured: per log, the measured bin means (bins x 6).
        counts: per log, the samples in each bin.
        noise: each channel's sample noise (N, N m; `residual.channel_noise`).
        seeds: the scatter's `run.seed`s.
        free: per log, whether its first row is the free-space bin.
    """

    def __init__(
        self,
        keys: list[FitKey],
        evaluate: Evaluator,
        measured: list[np.ndarray],
        counts: list[np.ndarray],
        noise: np.ndarray,
        seeds: Sequence[int],
        free: Sequence[bool] | None = None,
    ) -> None:
        self.keys, self.evaluate, self.measured = keys, evaluate, measured
        self.counts, self.noise, self.seeds = counts, noise, list(seeds)
        self.weights = [1.0 / np.sqrt(noise[None, :] ** 2 / c[:, None]) for c in counts]
        self.spans = np.array([k.span for k in keys])
        self.weighted_at = np.full(len(keys), np.nan)  # where `reweight` last ran
        self.free = list(free) if free is not None else [False] * len(measured)

    def values_of(self, z: np.ndarray) -> np.ndarray:
        """The keys' values (file units) at the scaled point `z`."""
        return np.array([k.unscaled(float(zi)) for k, zi in zip(self.keys, z, strict=True)])

    def scaled(self, values: Sequence[float]) -> np.ndarray:
        """The scaled point of the keys' `values`."""
        return np.array([k.scaled(float(v)) for k, v in zip(self.keys, values, strict=True)])

    def residual_of(self, sim: BinMeans) -> np.ndarray:
        """The weighted residuals of simulated bin means (all logs, flattened)."""
        return np.concatenate(
            [
                ((s - m) * w).ravel()
                for s, m, w in zip(sim, self.measured, self.weights, strict=True)
            ]
        )

    def residuals(self, points: Sequence[np.ndarray]) -> list[np.ndarray]:
        """The weighted residuals at each scaled point (their runs go together)."""
        sims = self.evaluate([self.values_of(z) for z in points])
        return [self.residual_of(s) for s in sims]

    def reweight(self, z: np.ndarray) -> np.ndarray:
        """Weight the residuals by the noise and the seed scatter at `z` (`SCATTER_SEEDS` runs
        per log): ``1 / sqrt(noise^2 / n + scatter^2)`` per bin and channel.

        Returns:
            Each residual's new weight over its old one (a Jacobian's rows scale by it).
        """
        runs = self.evaluate([self.values_of(z)] * len(self.seeds), self.seeds)
        old = self.weights
        self.weighted_at = np.array(z, dtype=float)
        self.weights = [
            1.0 / np.sqrt(self.noise[None, :] ** 2 / c[:, None] + sd**2)
            for c, sd in zip(self.counts, seed_scatter(runs), strict=True)
        ]
        return np.concatenate([(w / o).ravel() for w, o in zip(self.weights, old, strict=True)])

    def nuisance(self, z: np.ndarray) -> np.ndarray:
        """Residual columns of what the fit does not estimate at `z` (runs with the sensor's
        zero and drift drawn, `residual.nuisance_columns`). Weighted by them, a linear log's
        bins lose 20x and a screw log's stick-slip decides the fit (measured: mu 0.175 and a
        1.5 N bias for 0.18 and 0): they widen the intervals instead."""
        runs = self.evaluate([self.values_of(z)] * len(self.seeds), self.seeds, zero=True)
        return nuisance_columns(runs, self.weights)

    def sequences(self) -> list[np.ndarray]:
        """Index arrays into the residuals, one per log and channel, in depth order (a log's
        free-space bin, its first row, is a sequence of its own)."""
        sequences, start = [], 0
        for m, free in zip(self.measured, self.free, strict=True):
            idx = start + np.arange(m.size).reshape(m.shape)
            first = 1 if free else 0
            sequences += [idx[:first, c] for c in range(m.shape[1]) if first]
            sequences += [idx[first:, c] for c in range(m.shape[1])]
            start += m.size
        return sequences
