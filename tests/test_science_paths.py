"""The science layer on real turn-taking pairs (tests/fixtures/turn_taking_pairs.npz: best pairs of the committed
10,000-generation exports docs/runs/seed<N>, see turn_taking_pairs.md). The tiny archive fixtures never take
turns, so only these pairs reach the classifier's regular/chaotic split, the main work of
`evidence.measure_perturbations` and the pooling of `evidence.pool_perturbations`."""

import json
from pathlib import Path

import numpy as np
import pytest

from tt_jax.run import archive
from tt_jax.turn_taking.analysis import lyapunov, targets, virtual
from tt_jax.turn_taking.study import evidence
from tt_jax.turn_taking.config import Config

HERE = Path(__file__).parent
ROOT = HERE.parent
FIXTURE = HERE / "fixtures" / "turn_taking_pairs.npz"
EXPECTED = {"regular": 2, "chaotic": 3, "no turn-taking": 2}
TIMES, STRENGTHS, REPEATS = (340,), (0.0, 5.0), 2  # a subset of the evidence's 3 times, 6 strengths, 4 repeats
COMMITTED_STRENGTH = list(evidence.PERTURBATION_STRENGTHS).index(5.0)


@pytest.fixture(scope="module")
def pairs():
    with np.load(FIXTURE) as f:
        return {k: f[k] for k in f.files}


def _same_machine_as_the_evidence() -> bool:
    """The committed evidence was computed on CPU with JAX 0.10.2 (the exports' run.json says where they ran):
    exact numbers are compared only on such a machine, since another compiler rounds differently and a chaotic
    game amplifies the rounding."""
    made = json.loads((ROOT / "docs" / "runs" / "seed0" / "run.json").read_text())["computed_on"][0]
    here = archive.computed_on()
    return (made["platform"], made["jax"]) == (here["platform"], here["jax"])


def _label_of(p, i):
    return str(p["label"][i])


# --- the fixture ------------------------------------------------------------------------------------------

def test_the_fixture_is_what_the_committed_exports_and_evidence_hold(pairs):
    import sys

    sys.path.insert(0, str(HERE / "fixtures"))
    try:
        import make_turn_taking_pairs
    finally:
        sys.path.remove(str(HERE / "fixtures"))
    again = make_turn_taking_pairs.extract()  # also checks that every export's config is Config()
    assert sorted(again) == sorted(pairs)
    for k in pairs:
        np.testing.assert_array_equal(again[k], pairs[k], err_msg=k)
    assert {k: int(np.sum(pairs["label"] == k)) for k in EXPECTED} == EXPECTED
    assert len(set(pairs["seed"].tolist())) == len(pairs["seed"])  # each pair from another seed


def test_the_label_rule_and_the_targets_agree_with_the_fixtures_numbers(pairs):
    sw, share, lam = pairs["switches"], pairs["turn_share_a"], pairs["lyapunov"]
    turn_taking = pairs["label"] != "no turn-taking"
    np.testing.assert_array_equal(targets.takes_turns(sw, share), turn_taking)
    np.testing.assert_array_equal(targets.takes_turns(sw, share, targets.MIN_SWITCHES), turn_taking)
    for i in range(len(sw)):
        assert lyapunov.label(sw[i], lam[i], targets.MIN_SWITCHES, 0.01, share[i]) == _label_of(pairs, i), i
    # the two no-turn-taking pairs fail one rule each, and both have lambda above the threshold: a rule left out
    # would call them chaotic
    few = (~turn_taking) & (sw < targets.MIN_SWITCHES)
    one_sided = (~turn_taking) & ~targets.balanced(share)
    assert few.sum() == 1 and one_sided.sum() == 1 and not np.any(few & one_sided)
    assert targets.balanced(share[few]).all() and (sw[one_sided] >= targets.MIN_SWITCHES).all()
    assert (lam[~turn_taking] > 0.01).all()
    # the labels sit far from their thresholds
    assert np.all(np.abs(lam[pairs["label"] == "regular"]) < 0.002)
    assert np.all(lam[pairs["label"] == "chaotic"] > 0.07)
    assert np.all(sw[turn_taking] >= 20) and np.all(np.abs(share[turn_taking] - 0.5) < 0.05)


# --- the classifier -----------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def classified(pairs):
    """classify_pairs as `evidence.measure_seed` calls it, each pair with its own run's seed. The evidence
    classified 100 pairs of a seed in one call, whose tangent vectors split PRNGKey(seed) 100 ways: here the
    start of the tangent differs, so lambda agrees to ~1e-3, not bitwise; the noise-free trail is the same."""
    rows = []
    for i in range(len(pairs["seed"])):
        rows += lyapunov.classify_pairs(pairs["a"][i:i + 1], pairs["b"][i:i + 1], Config(), steps=1000, transient=200,
                                        min_switches=targets.MIN_SWITCHES, lambda_threshold=0.01,
                                        seed=int(pairs["seed"][i]), window=(340, 1000))
    return rows


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_the_classifier_gives_the_committed_labels(pairs, classified):
    assert [r["label"] for r in classified] == pairs["label"].tolist()
    lam = np.array([r["lyapunov"] for r in classified])
    np.testing.assert_allclose(lam, pairs["lyapunov"], atol=3e-3)
    for r in classified:  # conditional and finite-time exponents are reported for every pair
        for k in ("lambda_a_given_b", "lambda_b_given_a", "lyapunov_ft", "lambda_a_given_b_ft", "lambda_b_given_a_ft"):
            assert np.isfinite(r[k]), k
    for k in ("switches", "turn_share_a", "turn_performance"):
        got = np.array([r[k] for r in classified])
        if _same_machine_as_the_evidence():
            np.testing.assert_array_equal(got, pairs[k], err_msg=k)
        else:
            np.testing.assert_allclose(got, pairs[k], rtol=0.2, err_msg=k)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_a_batch_of_pairs_is_labelled_pair_by_pair(pairs, classified):
    """measure_seed classifies all of a seed's pairs in one call: each row must be its own pair's (the exponents
    of the batch are matched to the right trail)."""
    rows = lyapunov.classify_pairs(pairs["a"], pairs["b"], Config(), steps=1000, transient=200,
                                   min_switches=targets.MIN_SWITCHES, lambda_threshold=0.01, seed=0, window=(340, 1000))
    assert [r["label"] for r in rows] == pairs["label"].tolist()
    np.testing.assert_allclose([r["lyapunov"] for r in rows], [r["lyapunov"] for r in classified], atol=3e-3)
    for k in ("switches", "turn_share_a", "turn_performance", "interval_cv", "area"):
        np.testing.assert_array_equal([r[k] for r in rows], [r[k] for r in classified], err_msg=k)


# --- section 4.3: perturbations -----------------------------------------------------------------------------

class PairsRun:
    """What `evidence.measure_perturbations` reads of a run: its config and the best pair of a generation."""

    def __init__(self, a, b, generations):
        self.config = Config()
        self._pairs = {int(g): (a[i], b[i]) for i, g in enumerate(generations)}

    def best_pair(self, generation):  # the best pair alone: no elites to answer for
        return self._pairs[int(generation)]


@pytest.fixture(scope="module")
def perturbed(pairs, classified):
    """measure_perturbations per seed (each pair is its own run's, seed = the run's seed, as scripts/evidence.py
    calls it), with perturbation_batch's full result kept beside the reduced one."""
    raw, seeds, out = {}, {}, {}
    batch = virtual.perturbation_batch

    for i in range(len(pairs["seed"])):
        s, g = int(pairs["seed"][i]), int(pairs["generation"][i])
        seeds[s] = [dict(classified[i], generation=g)]

        def spy(*args, **kwargs):
            raw[s] = batch(*args, **kwargs)
            return raw[s]

        with pytest.MonkeyPatch.context() as m:
            m.setattr(virtual, "perturbation_batch", spy)
            out[s] = evidence.measure_perturbations(PairsRun(pairs["a"][i:i + 1], pairs["b"][i:i + 1], [g]), seeds[s],
                                                    1000, times=TIMES, strengths=STRENGTHS, repeats=REPEATS, seed=s)
    return dict(raw=raw, seeds=seeds, out=out)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_measure_perturbations_does_its_main_work_on_the_turn_taking_pairs(pairs, perturbed):
    raw, out = perturbed["raw"], perturbed["out"]
    cases = (1, len(virtual.TARGETS), len(TIMES), len(STRENGTHS), REPEATS)
    for i, s in enumerate(pairs["seed"].tolist()):
        label, g = _label_of(pairs, i), int(pairs["generation"][i])
        if label == "no turn-taking":  # nothing to perturb: the batch is not run
            assert s not in raw and out[s]["generations"] == [] and "assessable" not in out[s]
            continue
        r, o = raw[s], out[s]
        assert o["generations"] == [g]
        assert o["targets"] == list(virtual.TARGETS) and o["times"] == list(TIMES) and o["strengths"] == list(STRENGTHS)
        for partner in virtual.PARTNERS:
            for k in ("recovered", "time_to_divergence", "switches", "final_departure", "max_departure"):
                assert r[partner][k].shape == cases, (partner, k)
            assert np.asarray(o[partner]["recovered"]).shape == cases
            assert np.asarray(o[partner]["time_to_divergence"]).shape == cases
            assert r["curves"][partner].shape == (1, len(virtual.TARGETS), len(STRENGTHS), 1000)
        assert r["assessable"].shape == r["unperturbed_switches"].shape == (1, len(TIMES))
        assert r["trail_a"].shape == r["trail_b"].shape == (1, 1000, 2)
        # a pair that takes turns this much has exchanges left to recover after t0 + settle
        assert r["assessable"].all() and o["assessable"] == [[1]]
        assert r["unperturbed_switches"][0, 0] >= 10
        # the replay against the recording is exact, and the curves kept are those of the pair's label
        assert r["replay_max_deviation"].tolist() == [0.0] and o["replay_max_deviation"] == 0.0
        assert list(o["curves"]) == [label]
        assert np.asarray(o["curves"][label]["virtual"]).shape == (len(virtual.TARGETS), len(STRENGTHS),
                                                                   1000 // evidence.CURVE_EVERY)


@pytest.mark.slow  # needs a fixture of over 5 s on the 2-core machine: the full suite (CI) runs it
def test_a_perturbation_of_strength_zero_recovers_and_a_strong_one_diverges(pairs, perturbed):
    raw, out = perturbed["raw"], perturbed["out"]
    zero, strong = STRENGTHS.index(0.0), STRENGTHS.index(5.0)
    for s, r in raw.items():
        for partner in virtual.PARTNERS:
            assert r[partner]["recovered"][..., zero, :].all(), (s, partner)
            assert np.isnan(r[partner]["time_to_divergence"][..., zero, :]).all(), (s, partner)
            assert (r[partner]["max_departure"][..., zero, :] == 0).all(), (s, partner)  # bitwise the same game
            np.testing.assert_array_equal(r[partner]["switches"][..., zero, :],  # as many switches as unperturbed
                                          np.broadcast_to(r["unperturbed_switches"][:, None, :, None],
                                                          r[partner]["switches"][..., zero, :].shape))
            assert (np.asarray(out[s][partner]["time_to_divergence"])[..., zero, :] == -1).all()
            assert (np.asarray(out[s][partner]["recovered"])[..., zero, :] == 1).all()
            # a push of half a step's travel does move A: every pair diverges in some case
            assert np.isfinite(r[partner]["time_to_divergence"][..., strong, :]).any(), (s, partner)
            assert (r[partner]["max_departure"][..., strong, :] > 0).all(), (s, partner)


@pytest.mark.slow  # needs a fixture of over 5 s on the 2-core machine: the full suite (CI) runs it
def test_the_perturbations_are_the_committed_evidences(pairs, perturbed):
    """The random directions depend on (pair id = generation, t0, repeat) only, so a subset of the evidence's
    times, strengths and repeats gives its numbers for those cases."""
    if not _same_machine_as_the_evidence():
        pytest.skip(f"the evidence was computed on CPU with JAX 0.10.2; this is {archive.computed_on()}")
    for s, o in perturbed["out"].items():
        if "assessable" not in o:
            continue
        committed = json.loads((ROOT / "docs" / "results" / "evidence" / f"seed{s}.json").read_text())["perturbations"]
        j = committed["generations"].index(o["generations"][0])
        t = committed["times"].index(TIMES[0])
        assert committed["assessable"][j][t] == o["assessable"][0][0]
        for partner in virtual.PARTNERS:
            for k in ("recovered", "time_to_divergence"):
                want = np.asarray(committed[partner][k][j])[:, t, COMMITTED_STRENGTH, :REPEATS]
                got = np.asarray(o[partner][k][0])[:, 0, STRENGTHS.index(5.0)]
                np.testing.assert_array_equal(got, want, err_msg=f"seed {s} {partner} {k}")


@pytest.mark.slow  # needs a fixture of over 5 s on the 2-core machine: the full suite (CI) runs it
def test_pool_perturbations_pools_the_turn_taking_pairs_of_every_seed(pairs, perturbed):
    seeds, out = perturbed["seeds"], perturbed["out"]
    pooled = evidence.pool_perturbations(seeds, out, permutations=20)
    assert pooled["pairs"] == EXPECTED["regular"] + EXPECTED["chaotic"]
    assert pooled["regular"] == EXPECTED["regular"] and pooled["chaotic"] == EXPECTED["chaotic"]
    assert pooled["assessable_pairs"] == pooled["pairs"]
    assert pooled["threshold"] == virtual.THRESHOLD and pooled["settle"] == virtual.SETTLE
    rows = pooled["rows"]
    assert len(rows) == len(virtual.PARTNERS) * len(virtual.TARGETS) * (len(TIMES) + 1) * len(STRENGTHS)
    # each group's broken pairs, counted here from the per-seed numbers: a pair breaks when more than half of
    # its cases do not recover
    label_of = {s: rows_[0]["label"] for s, rows_ in seeds.items()}
    for row in rows:
        g, si = virtual.TARGETS.index(row["target"]), STRENGTHS.index(row["strength"])
        for kind in ("regular", "chaotic"):
            members = [s for s, o in out.items() if "assessable" in o and label_of[s] == kind]
            broken = sum(
                int(np.sum(1 - np.asarray(out[s][row["partner"]]["recovered"])[0, g, :, si]) > REPEATS * len(TIMES) / 2)
                for s in members
            )
            assert row[kind]["pairs"] == len(members) == EXPECTED[kind], row
            assert row[kind]["broken"] == broken, (row, kind)
            if row["strength"] == 0.0:
                assert broken == 0
        assert row["auc"]["broken"] + row["auc"]["unbroken"] == pooled["pairs"]  # every pair has its lambda_{A|B}
    assert any(row["regular"]["broken"] + row["chaotic"]["broken"] for row in rows)  # strength 5 breaks some
    # seeds whose pairs do not take turns add nothing; none at all: no pairs
    assert evidence.pool_perturbations({s: seeds[s] for s in (2, 7)}, {s: out[s] for s in (2, 7)}) == dict(pairs=0)
