"""A decided study's page, RESULTS/index.html (docs/studies.md, "The study's page"): one self-contained file, like
the run report, holding the plan in words, each look, the forest plot and the table, the per-seed values, each
arm's curves across its seeds (the model's: its plug's `CURVES`, e.g. fitness and turn performance), and a link to
each seed's export and run report. Model-free."""

from __future__ import annotations

import base64
import html
import io
import json
import os
from pathlib import Path

import numpy as np

from tt_jax.study import design
from tt_jax.study.common import figure, fmt
from tt_jax.study.flow import decided_rows, interval_words

STYLE = """body{font:14px/1.45 system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:12.5px}td,th{border:1px solid #ccc;padding:3px 6px;
vertical-align:top}th{background:#f3f3f3}img{max-width:100%}.word{font-weight:bold}code{background:#f5f5f5}"""


def png(fig) -> str:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100, bbox_inches="tight")
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode()


def curves(arms: dict, histories: dict, panels):
    """Each arm's curves over generations, one panel for each (metrics key, y label) of `panels` ("best_fitness":
    the mean of A's and B's): every seed a thin line, the arm's median over its seeds thick."""
    fig, axes = figure(1, len(panels), figsize=(10, 3.4))
    axes = np.atleast_1d(axes)
    colours = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd")
    for i, (arm, seeds) in enumerate(arms.items()):
        for ax, (key, _) in zip(axes, panels):
            series = []
            for s in seeds:
                h = histories[s]
                y = (np.asarray(h["best_fitness_a"]) + np.asarray(h["best_fitness_b"])) / 2 if key == "best_fitness" \
                    else np.asarray(h[key])
                ax.plot(h["generation"], y, color=colours[i % 4], lw=0.4, alpha=0.35)
                series.append(y)
            length = min(len(y) for y in series)
            ax.plot(histories[seeds[0]]["generation"][:length], np.median([y[:length] for y in series], axis=0),
                    color=colours[i % 4], lw=1.8, label=f"{arm} (median of {len(seeds)} seeds)")
    for ax, (_, label) in zip(axes, panels):
        ax.set_ylabel(label)
        ax.set_xlabel("generation")
    axes[-1].legend(fontsize=8, frameon=False)
    return fig


def plan_words(study: design.Study, plan: dict, result: dict) -> str:
    arms = "".join(f"<li><b>{html.escape(a.name)}</b>: seeds {design.span(a.seeds)}, config "
                   f"<code>{html.escape(json.dumps(a.config) if a.config else 'the default')}</code></li>"
                   for a in study.arms)
    seq = result.get("planned_looks")
    if result.get("spending"):
        alphas = ", ".join(f"{x['seeds']} seeds an arm at alpha {x['alpha']:.3g}" for x in result["looks"])
        looks = (f"<p>Sequential: looks at {', '.join(map(str, seq))} seeds an arm, alpha {plan['rule']['alpha']} "
                 f"spent by {html.escape(result['spending'])} spending as a Bonferroni split over the looks; the study "
                 f"stops at the first look where every row is decided. Looks reached: {alphas}. Status: "
                 f"<b>{html.escape(result['status'])}</b>.</p>")
    else:
        looks = "<p>One look, at every seed.</p>"
    if "deviations" in result:
        each = "".join(f"<li>{html.escape(str(d.get('number', '')))}, {html.escape(str(d.get('date', '')))}: "
                       f"{html.escape(str(d.get('what', d.get('text', ''))))}</li>" for d in result["deviations"])
        words = "; ".join(f"look {x['look']}: " + ", ".join(f"{html.escape(w)} (registered rule: "
                                                          f"{html.escape(x['registered_words'][n])})"
                                                          for n, w in x["words"].items()) for x in result["looks"])
        looks += (f"<p><b>Deviations from the plan</b> (deviations.json, preregistration.md):</p><ul>{each}</ul>"
                  f"<p>The words by look, as decided and under the registered rule: {words}.</p>")
    rows = "".join(f"<li><code>{html.escape(r['name'])}</code> (family {html.escape(str(r['family']))}): "
                   + (html.escape(f"{r['measure']} of {r['arms'][0]} {'above' if r['direction'] > 0 else 'below'} "
                                  f"{r['arms'][1]}, band ±{r['band']:g}: {r['measure_text']}")
                      if r["kind"] == "comparison" else
                      html.escape(f"paper claim {r['claim']} on {r['arm']}: {r['paper']}") if r["kind"] == "paper" else
                      html.escape(f"{r['paper']}: registered, not tested")) + "</li>"
                   for r in result["claims"])
    return (f"<h2>The plan</h2><p>{html.escape(plan.get('title', study.name))}. {study.generations} generations a "
            f"seed; plan SHA-256 <code>{result['plan_sha256'][:16]}…</code>; alpha {plan['rule']['alpha']}, Holm "
            f"within each family.</p><ul>{arms}</ul>{looks}<p>Rows:</p><ul>{rows}</ul>")


def table_html(result: dict) -> str:
    levels = any("interval_confidence" in r for r in result["claims"])
    head = (f"<tr><th>row</th><th>effect [{'interval at the look&#39;s level' if levels else '95 % interval'}]</th>"
            "<th>seeds</th><th>n_min</th><th>p (Holm)</th><th>decided at look</th><th>verdict</th></tr>")
    body = []
    for r in decided_rows(result):
        low, high = r["interval"]
        level, registered = interval_words(r)
        level = f" ({html.escape(level)})" if level else ""
        seeds = (f"{r['defined_x']} and {r['defined_y']} defined" if r["kind"] == "comparison" else
                 f"{r['k']} of {r['n']} ({r['defined']} defined)")
        look = r.get("decided_at_look") or "none"
        word = html.escape(r["verdict"]) + (f"<br><small>{html.escape(r['reason'])}</small>" if r.get("reason") else "")
        if registered:
            word += f"<br><small>{html.escape(registered)}</small>"
        body.append(f"<tr><td><code>{html.escape(r['name'])}</code></td><td>{html.escape(r['summary_of'])} "
                    f"{fmt(r['summary'])} [{fmt(low)}, {fmt(high)}]{level}</td><td>{seeds}</td><td>{r['n_min']}</td>"
                    f"<td>{fmt(r['p_corrected'], 2)} (m = {r['m']})</td><td>{look}</td>"
                    f"<td class=word>{word}</td></tr>")
    return f"<table>{head}{''.join(body)}</table>"


def per_seed_html(result: dict) -> str:
    body = []
    for r in decided_rows(result):
        groups = ({r["arm"]: {s: v["effect"] for s, v in r["per_seed"].items()}} if r["kind"] == "paper"
                  else r["per_arm"])
        for arm, values in groups.items():
            cells = ", ".join(f"{s}: {fmt(v)}" for s, v in sorted(values.items(), key=lambda kv: int(kv[0])))
            body.append(f"<tr><td><code>{html.escape(r['name'])}</code></td><td>{html.escape(arm)}</td>"
                        f"<td>{cells}</td></tr>")
    return f"<table><tr><th>row</th><th>arm</th><th>seed: value</th></tr>{''.join(body)}</table>"


def links(study: design.Study, result: dict, out: Path) -> str:
    items = []
    for arm, seeds in result["arms"].items():
        for s in seeds:
            export = Path(study.export_dir(arm, s))
            rel = os.path.relpath(export, out)
            report = export / "report.html"
            items.append(f"<li>seed {s} ({html.escape(arm)}): <a href='{html.escape(rel)}/'>export</a>"
                         + (f", <a href='{html.escape(os.path.relpath(report, out))}'>run report</a>"
                            if report.is_file() else
                            f", run report: <code>tt-jax report {html.escape(str(export))} --out "
                            f"{html.escape(str(report))}</code>") + "</li>")
    return f"<h2>The seeds</h2><ul>{''.join(items)}</ul>"


def page(study: design.Study, plan: dict, *, result: dict, forest_png: Path, histories: dict, out: Path,
         plug) -> str:
    """The whole page as text. `histories`: {seed: run.history()} of the seeds the result decided on."""
    forest = "data:image/png;base64," + base64.b64encode(Path(forest_png).read_bytes()).decode()
    curve = png(curves(result["arms"], histories, plug.CURVES))
    return (f"<!doctype html><html><head><meta charset=utf-8><title>study {html.escape(study.name)}</title>"
            f"<style>{STYLE}</style></head><body><h1>Study {html.escape(study.name)}</h1>"
            f"{plan_words(study, plan, result)}<h2>What it decided</h2>{table_html(result)}"
            f"<img alt='forest plot' src='{forest}'><h2>Per-seed values</h2>{per_seed_html(result)}"
            f"<h2>Evolution, by arm</h2><img alt='{html.escape(plug.CURVES_ALT)}' src='{curve}'>"
            f"{links(study, result, out)}</body></html>\n")
