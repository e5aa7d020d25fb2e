"""Regular against chaotic pairs with the generation held fixed, without extrapolation: matched windows
(docs/preregistration.md, "Comparisons at a fixed generation").

The run is cut into windows of `width` generations; a window is matched when its pairs include both labels; the
seed's effect is the weighted mean over matched windows of (mean chaotic outcome - mean regular outcome), each
window weighted n_r n_c / (n_r + n_c). A straight line fitted over the whole run would instead reach into
generations where one label has no pair at all.
"""

from __future__ import annotations

import math

import numpy as np

from tt_jax.study import sums

MIN_PAIRS = 5  # regular and chaotic pairs (each) the matched windows must hold for the effect to be defined


def window_of(generation: int, width: int) -> int:
    return int(generation) // int(width)


def matched_windows(generations, labels, width: int) -> set[int]:
    """The windows holding at least one regular and one chaotic pair."""
    kinds: dict = {}
    for g, label in zip(generations, labels):
        kinds.setdefault(window_of(g, width), set()).add(label)
    return {w for w, k in kinds.items() if {"regular", "chaotic"} <= k}


def matched_effect(generations, labels, outcomes, width: int, min_pairs: int = MIN_PAIRS) -> dict:
    """The matched-window effect chaotic - regular of `outcomes` (nan outcomes left out, as are pairs of other
    labels), with the pairs it rests on. effect is nan (undefined) when the matched windows hold fewer than
    `min_pairs` regular or chaotic pairs with an outcome."""
    g = np.asarray(generations, int)
    lab = np.asarray(labels, object)
    y = np.asarray(outcomes, float)
    keep = ~np.isnan(y) & np.isin(lab, ["regular", "chaotic"])
    g, lab, y = g[keep], lab[keep], y[keep]
    windows = sorted(matched_windows(g, lab, width))
    numerator = weights = 0.0
    regular = chaotic = 0
    per_window = []
    for w in windows:
        inside = (g // width) == w
        r, c = y[inside & (lab == "regular")], y[inside & (lab == "chaotic")]
        weight = len(r) * len(c) / (len(r) + len(c))
        numerator += weight * (c.mean() - r.mean())
        weights += weight
        regular, chaotic = regular + len(r), chaotic + len(c)
        per_window.append(dict(window=[int(w * width), int((w + 1) * width)], regular=len(r), chaotic=len(c),
                               difference=float(c.mean() - r.mean())))
    ok = regular >= min_pairs and chaotic >= min_pairs
    return dict(effect=float(numerator / weights) if ok else float("nan"), regular_pairs=regular,
                chaotic_pairs=chaotic, windows=per_window,
                why=None if ok else f"matched windows hold {regular} regular and {chaotic} chaotic pairs "
                                    f"(at least {min_pairs} of each needed)")


def linear_effect(generations, labels, outcomes, scale: float = 1000.0) -> float:
    """The label's coefficient in the least-squares fit outcome ~ 1 + generation / scale + chaotic: the
    exploratory claims' adjustment (claims.label_effect), which extrapolates where one label is absent from a
    stretch of generations, unlike matched_effect. nan with fewer than four pairs, one label missing, or the
    label confounded with the generation (a rank-deficient fit)."""
    g = np.asarray(generations, float)
    lab = np.asarray(labels, object)
    y = np.asarray(outcomes, float)
    keep = ~np.isnan(y) & np.isin(lab, ["regular", "chaotic"])
    g, lab, y = g[keep], lab[keep], y[keep]
    chaotic = (lab == "chaotic").astype(float)
    if len(y) < 4 or chaotic.sum() in (0, len(y)):
        return math.nan
    X = np.column_stack([np.ones(len(y)), g / scale, chaotic])
    try:
        return sums.least_squares(X, y)[2]
    except ValueError:  # the label confounded with the generation: no effect with the generation held fixed
        return math.nan
