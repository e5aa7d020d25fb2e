"""Choosing a run's archived generations, as every analysis and the report name them on the command line
(--generations), and the best pair of each: the archive's own vocabulary, below the study and the models."""

from __future__ import annotations

import numpy as np

from tt_jax.run.archive import ArchiveError, Run


def parse_generations(text: str, run: Run) -> list[int]:
    """Archived generations from 'last', 'all', '0,100,2000', 'step:S' (every S-th generation: the archived
    multiples of S), 'spread:K' (K evenly spaced among the archived ones, first and last included) or 'A-B:S'
    (A to B in steps of S). Every one must be archived (a run folder archives every generation; an export
    keeps some, and says which). The old 'every:K' meant spread:K but read as step:K, and so it is refused."""
    archived = np.asarray(run.generations)
    n = len(archived)
    if n == 0:
        raise ArchiveError(f"{run.path} has no archived generation yet; let tt-jax evolve run longer")
    text = text.strip()
    if text.startswith("every:"):
        raise ArchiveError(f"--generations {text}: 'every:K' is no longer accepted (it meant K evenly spaced, not "
                           f"every K-th); write step:S for the archived multiples of S or spread:K for K evenly "
                           f"spaced among the archived ones, first and last included")
    try:
        if text == "last":
            gens = [int(archived[-1])]
        elif text == "all":
            gens = archived.tolist()
        elif text.startswith("step:"):
            s = int(text[len("step:"):])
            if s < 1:
                raise ValueError
            gens = [int(g) for g in archived if g % s == 0]
        elif text.startswith("spread:"):
            k = int(text[len("spread:"):])
            if k < 1:
                raise ValueError
            gens = sorted(set(archived[np.linspace(0, n - 1, min(k, n)).round().astype(int)].tolist()))
        elif "-" in text and ":" in text:
            span, step = text.split(":")
            low, high = (int(x) for x in span.split("-"))
            if int(step) < 1 or high < low:
                raise ValueError
            gens = list(range(low, high + 1, int(step)))
        else:
            gens = [int(x) for x in text.split(",")]
    except ValueError:
        raise ArchiveError(f"--generations: expected 'last', 'all', 'step:S', 'spread:K', 'A-B:S' or a list like "
                           f"0,100,2000; got {text!r}") from None
    for g in gens:
        run.check_generation(g)
    return [int(g) for g in gens]


def elite_generations(generations, run: Run) -> list[int]:
    """`generations` (chosen with parse_generations), each of which must hold all elites (an export keeps them
    more sparsely than the best pair): a measure of the elites refuses, in one line, what it cannot measure."""
    for g in generations:
        run.check_elites(g)
    return [int(g) for g in generations]


def best_pairs(run: Run, generations) -> tuple[np.ndarray, np.ndarray]:
    """The best agent of A and of B at each generation: ([G, D], [G, D])."""
    pairs = [run.best_pair(g) for g in generations]
    return np.stack([a for a, _ in pairs]), np.stack([b for _, b in pairs])
