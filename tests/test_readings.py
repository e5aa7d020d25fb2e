"""Exploratory readings of a comparison row (tt_jax/study/readings.py), against values counted by hand."""

import pytest

from tt_jax.study import readings


def test_the_readings_of_a_comparison_count_what_the_shift_leaves_out():
    per_arm = {"x": {0: 0.9, 1: 0.85, 2: 0.1, 3: 0.2}, "y": {4: None, 5: None, 6: 0.1, 7: 0.3, 8: 0.0}}
    r = readings.comparison(per_arm, ["x", "y"], above=0.8, undefined_as=0.0, resamples=2000)
    assert r["undefined"] == {"x": 0, "y": 2}
    assert r["undefined_p"] == pytest.approx(0.4444444, abs=1e-6)  # Fisher, 0 of 4 against 2 of 5: 20 / 45 by hand
    d = r["difference_of_means"]
    assert d["difference"] == pytest.approx((0.9 + 0.85 + 0.1 + 0.2) / 4 - 0.4 / 3)
    assert d["interval"][0] < d["difference"] < d["interval"][1]
    assert r["above"]["seeds"] == {"x": 2, "y": 0} and r["above"]["defined"] == {"x": 4, "y": 3}
    filled = r["undefined_counted"]  # y's undefined seeds put back as 0: y is 0, 0, 0.1, 0.3, 0
    assert filled["value"] == 0.0 and filled["method"] == "exact permutation of midranks (ties)"
    # the 20 differences x_i - y_j sorted: ten up to 0.2, ten from 0.55 (0.85 - 0.3) on: the median (0.2 + 0.55) / 2
    assert filled["shift"] == pytest.approx(0.375)
    empty = readings.comparison({"x": {0: None}, "y": {1: 0.5}}, ["x", "y"], above=0.8)
    assert empty["difference_of_means"] is None and empty["above"]["p"] is None
