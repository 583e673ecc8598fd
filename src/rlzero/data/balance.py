"""Sampling weights that spread draws evenly over the kinds of state a set holds, not over its steps.

A reward-free set spends its steps where its policies end up: quadruped rollouts are upside down for most of
each episode (97% of their steps are not upright), so a uniform draw of goals or training frames almost
never shows the upright bodies that users film. Clustering the standardised states (FAISS k-means) and
weighting each row by one over its cluster's size makes every cluster equally likely, whatever its share of
the steps. No reward or task enters: only where the states lie.
"""

from __future__ import annotations

import numpy as np


def cluster_balanced_weights(states: np.ndarray, clusters: int, seed: int = 0, fit_rows: int = 50_000) -> np.ndarray:
    """Probabilities (N,) summing to 1: uniform over ``clusters`` k-means clusters of the standardised states,
    then uniform within each. The clusters are fitted on at most ``fit_rows`` evenly spaced rows."""
    import faiss

    states = np.asarray(states, np.float32)
    if states.ndim != 2 or len(states) == 0:
        raise ValueError(f"states must be a non-empty (N, dim) array, got shape {states.shape}")
    if not 1 <= clusters <= len(states):
        raise ValueError(f"clusters must be between 1 and the {len(states)} states, got {clusters}")
    x = (states - states.mean(0)) / (states.std(0) + 1e-6)
    fit = x[:: max(1, len(x) // fit_rows)]
    km = faiss.Kmeans(x.shape[1], clusters, niter=20, seed=seed, max_points_per_centroid=max(256, len(fit) // clusters))
    km.train(np.ascontiguousarray(fit))
    _, label = km.index.search(np.ascontiguousarray(x), 1)
    label = label[:, 0]
    weights = 1.0 / np.bincount(label, minlength=clusters)[label]
    return weights / weights.sum()
