"""The non-dominated (Pareto) set of a list of objective vectors, all to be
minimised, and the scalarisations used to choose one design from it: a
weighted sum of objectives normalised by the front's ideal and nadir
points, or an ε-constraint choice."""

from __future__ import annotations

import numpy as np


def non_dominated(f: np.ndarray) -> np.ndarray:
    """Boolean mask of the rows of ``f`` (n, k), every column minimised,
    that no other row dominates (another row ≤ in every objective and < in
    one). Of identical rows one is kept. Rows with a NaN are never kept."""
    f = np.asarray(f, dtype=float)
    n = f.shape[0]
    mask = np.zeros(n, dtype=bool)
    ok = np.flatnonzero(np.all(np.isfinite(f), axis=1))
    if ok.size == 0:
        return mask
    # sorted by the sum first, so that early rows remove many
    order = ok[np.argsort(f[ok].sum(axis=1), kind="stable")]
    cand = f[order]
    keep = order
    i = 0
    while i < len(cand):
        # a row survives row i if it beats it somewhere (row i itself kept)
        better = np.any(cand < cand[i], axis=1)
        better[i] = True
        cand, keep = cand[better], keep[better]
        i = int(np.count_nonzero(better[:i])) + 1
    mask[keep] = True
    return mask


def normaliser(front_f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ideal, scale): the front's per-objective minimum and its range to
    the nadir point (the front's maximum); a range of 0 becomes 1."""
    ideal = front_f.min(axis=0)
    scale = front_f.max(axis=0) - ideal
    scale[~(scale > 0)] = 1.0
    return ideal, scale


class Scalarisation:
    """One number to minimise per design: the weighted normalised sum, or
    with ε-bounds the first free objective (normalised), the bounds as
    constraints."""

    def __init__(self, objs, w, eps, ideal, scale):
        self.w = w
        self.eps = eps
        self.ideal = ideal
        self.scale = scale
        self.primary = next((i for i in range(len(objs)) if i not in eps), 0)

    def value(self, f: np.ndarray) -> np.ndarray:
        g = (f - self.ideal) / self.scale
        return g[:, self.primary] if self.eps else g @ self.w

    def eps_margins(self, f: np.ndarray) -> np.ndarray:
        """(n, e) ≥ 0 where each ε-bound holds (normalised)."""
        cols = [(b - f[:, i]) / self.scale[i] for i, b in self.eps.items()]
        return np.column_stack(cols) if cols else np.zeros((f.shape[0], 0))

    def rank(self, f: np.ndarray, feasible: np.ndarray) -> np.ndarray:
        """value, with designs missing an ε-bound after all that meet them
        (ordered by how far they miss)."""
        v = self.value(f)
        if self.eps:
            miss = np.max(np.maximum(-self.eps_margins(f), 0.0), axis=1)
            v = np.where(miss > 0, 1e6 + miss, v)
        return np.where(feasible, v, np.inf)
