"""The forest plot of a decided study: one panel per family, one row per claim. Each row shows the per-seed
values as dots (one colour per group of seeds; seeds with equal values stacked, so each can be counted), the
summary (median, fraction of seeds or shift) as a diamond with the interval its word was decided by (95 % unless
the row's x label names another), the null as a line, the
negligible band shaded, and the verdict word beside it, with n under it. The claims of one family measure
different things, so each row has its own x axis, labelled with its unit. A row with no defined seed says why
in place of its dots. One legend for the figure names the groups."""

from __future__ import annotations

import math

from tt_jax.study.words import Word

COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd")
WORD_COLOURS = {Word.REPRODUCED: "#1a7f37", Word.CONTRADICTED: "#b42318", Word.NO_EFFECT: "#555555"}


def _finite(values) -> list[float]:
    return [float(v) for v in values if v is not None and math.isfinite(float(v))]


def draw(rows: list[dict], title: str, groups=()):
    """`rows`: dicts with family, label, points ({group: [values]}), summary, interval, null, band (or None),
    verdict and summary_of, in the order the plan lists them; `groups`: names (arms) whose colours are fixed in
    this order, as the study's other figures colour them. Returns a matplotlib Figure."""
    if not rows:
        raise ValueError("a forest plot needs at least one decided claim")
    families = list(dict.fromkeys(r["family"] for r in rows))
    counts = [sum(r["family"] == f for r in rows) for f in families]
    from matplotlib.figure import Figure  # no pyplot: see tt_jax.study.common.figure

    fig = Figure(figsize=(9.5, 0.95 * len(rows) + 0.75 * len(families) + 0.6))
    fig.suptitle(title, fontsize=10, y=1.0, va="bottom")  # above the first panel; savefig's tight box keeps it
    panels = fig.subfigures(len(families), 1, height_ratios=[c + 0.8 for c in counts], squeeze=False)[:, 0]
    legend: dict = {}
    colours: dict = {g: COLOURS[i % len(COLOURS)] for i, g in enumerate(groups)}
    for panel, family, count in zip(panels, families, counts):
        panel.suptitle(f"family {family}", fontsize=9, x=0.02, ha="left")
        axes = panel.subplots(count, 1, squeeze=False)[:, 0]
        height = count + 0.8  # in rows: the family's title and margins take the 0.8
        panel.subplots_adjust(left=0.33, right=0.8, hspace=1.4, top=1 - 0.45 / height, bottom=0.45 / height)
        for ax, row in zip(axes, (r for r in rows if r["family"] == family)):
            _row(ax, row, legend, colours)
    if legend:
        fig.legend(list(legend.values()), list(legend.keys()), loc="upper right", fontsize=7, frameon=False,
                   bbox_to_anchor=(1.0, 1.0), title="seeds of", title_fontsize=7)
    return fig


def stacked(xs: list[float], base: float, height: float = 0.38) -> list[float]:
    """y of each value: `base`, then one step higher for each earlier equal value, so that equal seeds stay
    visible and countable; the steps shrink so that the highest stack fits in `height`."""
    counts: dict = {}
    for x in xs:
        counts[x] = counts.get(x, 0) + 1
    step = min(0.07, height / max(counts.values())) if counts else 0.0
    seen: dict = {}
    out = []
    for x in xs:
        out.append(base + step * seen.get(x, 0))
        seen[x] = seen.get(x, 0) + 1
    return out


def group_of(label: str) -> str:
    """The seeds a group of dots is of (an arm), from its label ("noise_0.2 - median(noise_0.05)": noise_0.2)."""
    return label.split(" - ")[0]


def _row(ax, row: dict, legend: dict, colours: dict) -> None:
    null, band = row["null"], row["band"]
    if band is not None:
        ax.axvspan(null - band, null + band, color="#dddddd", zorder=0)
    if null is not None:
        ax.axvline(null, color="#888888", lw=0.8, zorder=1)
    groups = len(row["points"])
    for i, (group, values) in enumerate(row["points"].items()):
        xs = _finite(values)
        base = 0.5 + 0.08 * i if groups > 1 else 0.55  # above the summary
        colour = colours.setdefault(group_of(group), COLOURS[len(colours) % len(COLOURS)])  # one colour an arm
        handle = ax.scatter(xs, stacked([round(x, 9) for x in xs], base, 0.98 - base - 0.08 * (groups - 1 - i)),
                            s=14, color=colour, alpha=0.75, zorder=2, edgecolors="none")
        legend.setdefault(group_of(group), handle)
    if row.get("empty"):
        ax.text(0.5, 0.62, f"no value drawn: {row['empty']}", transform=ax.transAxes, ha="center", va="center",
                fontsize=7, color="#7a5a00")
    low, high = row["interval"]
    summary = row["summary"]
    if len(_finite([low, high])) == 2:
        ax.plot([low, high], [0.3, 0.3], color="black", lw=1.6, zorder=3)
    if _finite([summary]):
        ax.scatter([summary], [0.3], marker="D", s=36, color="black", zorder=4)
    ax.set_ylim(0, 1)
    ax.set_yticks([])
    ax.tick_params(axis="x", labelsize=7)
    if row.get("unit"):
        ax.set_xlabel(row["unit"], fontsize=6.5, labelpad=1)
    ax.text(-0.02, 0.5, row["label"], transform=ax.transAxes, ha="right", va="center", fontsize=7.5)
    word = row["verdict"]
    ax.text(1.02, 0.62, word, transform=ax.transAxes, ha="left", va="center", fontsize=8, fontweight="bold",
            color=WORD_COLOURS.get(word, "#7a5a00"))
    if row.get("n"):
        ax.text(1.02, 0.22, row["n"], transform=ax.transAxes, ha="left", va="center", fontsize=6.5, color="#444444")
