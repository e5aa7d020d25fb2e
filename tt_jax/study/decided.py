"""What a decision writes (docs/studies.md): a look's record (RESULTS/looks/look<K>.json, the workflow's step
between looks), the decided study's files (RESULTS/results.json, table.md, per_seed.md, forest.png and
index.html) and, from results.json, its readings (RESULTS/readings.json). Model-free."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tt_jax.config import ConfigError
from tt_jax.run.files import write_atomic
from tt_jax.study import common, design, flow, forest, page, readings
from tt_jax.study.common import cell
from tt_jax.study.words import Word


def write_decided(study: design.Study, plan: dict, *, measured: dict, plug, histories, compared: list) -> dict:
    """Every row decided on the measured seeds (`flow.analyse`), written as results.json, the two tables, the
    forest plot and the page, and, where the study compares, comparison.md beside `compared` (`compared(study)`,
    read before anything is measured); `histories(seeds)`: {seed: its run's history} of the seeds decided on.
    Returns the result."""
    out = Path(study.results)
    result = flow.analyse(study, plan, measured, plug=plug)
    tables = {"table.md": flow.markdown_table(result), "per_seed.md": flow.per_seed_table(result)}
    figure = forest.draw(flow.forest_rows(result), f"study {study.name}", groups=list(result["arms"]))
    decided_on = histories([s for seeds in result["arms"].values() for s in seeds])
    common.write_results(out, "results", result)
    for name, text in tables.items():
        write_atomic(out / name, text + "\n")
    forest_png = common.write_figure(out, "forest", figure)
    text = page.page(study, plan, result=result, forest_png=forest_png, histories=decided_on, out=out, plug=plug)
    write_atomic(out / "index.html", text)
    if study.compare:
        write_atomic(out / "comparison.md", comparison_table(result, compared, label=study.name) + "\n")
    return result


def compared(study: design.Study) -> list[tuple[str, dict]]:
    """The results study.yaml's `compare` names, each (label, its JSON with a 'claims' list), read or refused."""
    out = []
    for label, file in study.compare:
        try:
            data = json.loads(Path(file).read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ConfigError(f"compare {label!r}: no such file {file}") from None
        except (OSError, ValueError) as err:  # JSONDecodeError and UnicodeDecodeError are ValueErrors
            raise ConfigError(f"compare {label!r}: {file} is not a readable results JSON ({err})") from None
        if not isinstance(data, dict) or not isinstance(data.get("claims"), list):
            raise ConfigError(f"compare {label!r}: {file} has no 'claims' list (a results.json, or a frozen record of "
                              f"another rule's words)")
        out.append((label, data))
    return out


def comparison_table(result: dict, others: list[tuple[str, dict]], *, label: str) -> str:
    """Per row, the word (and k of n) each of `others` ((label, results)) gave the claim of that name, beside this
    study's (`label`); "same word" compares this study's with the first of them ("—" where that has no such
    claim)."""
    def said(claims: list[dict], name: str) -> str:
        r = next((r for r in claims if r["name"] == name), None)
        if r is None:
            return "—"
        return r["verdict"] + ("" if r["verdict"] == Word.NOT_TESTED else f" ({r['k']} of {r['n']})")

    labels = [other for other, _ in others] + [label]
    lines = [f"| § | claim | {' | '.join(labels)} | same word |", "|" + "---|" * (len(labels) + 3)]
    for r in result["claims"]:
        first = next((e for e in others[0][1]["claims"] if e["name"] == r["name"]), None)
        same = "—" if first is None else ("yes" if first["verdict"] == r["verdict"] else "no")
        words = " | ".join(said(data["claims"], r["name"]) for _, data in others + [("", result)])
        claim = f"{r['paper']} (`{r['name']}`)" if r.get("paper") else f"`{r['name']}`"
        lines.append(f"| {r.get('section', r['family'] or '—')} | {cell(claim)} | {words} | {same} |")
    return "\n".join(lines)


def write_look(study: design.Study, plan: dict, *, measured: dict, look: int, plug) -> dict:
    """RESULTS/looks/look<K>.json: the looks up to K decided, and whether the study stops at or before K; returns
    the record written."""
    seq = design.looks(study, plan)
    if look > len(seq["looks"]):
        raise ConfigError(f"--look {look}: the plan has {len(seq['looks'])} looks")
    n = seq["looks"][look - 1]
    upto = {s: v for s, v in measured.items() if any(s in a.seeds[:n] for a in study.arms)}
    result = flow.analyse(study, plan, upto, plug=plug)
    reached = result["looks"][-1]["look"]
    if reached < look and not result["stop"]:
        raise ConfigError(f"look {look} needs {n} seeds an arm measured; only look {reached}'s are")
    record = dict(plan_sha256=plan["sha256"], look=look, seeds=n, stop=bool(result["stop"]), looks=result["looks"],
                  status=result["status"], rows=[look_numbers(r) for r in flow.decided_rows(result)])
    common.write_results(Path(study.results) / "looks", f"look{look}", record)
    return record


def look_numbers(row: dict) -> dict:
    """A row's numbers as a look decided them: the word, the look, the summary with its interval, the p values,
    and each arm's defined seeds and median (a comparison) or the k of n (a paper claim)."""
    out = {k: row[k] for k in ("name", "verdict", "decided_at_look", "look_seeds", "alpha", "summary_of", "summary",
                               "interval", "p", "p_corrected", "n_min", "reason")}
    out.update({k: row[k] for k in ("interval_confidence", "interval_method", "registered_verdict",
                                    "registered_interval", "registered_interval_confidence",
                                    "registered_interval_method") if k in row})  # a rule not the registered plans'

    if row["kind"] == "comparison":
        out["arms"] = {arm: dict(seeds=len(v), defined=len(d := [x for x in v.values() if x is not None]),
                                 median=float(np.median(d)) if d else None) for arm, v in row["per_arm"].items()}
    else:
        out.update(k=row["k"], n=row["n"])
    return out


def write_readings(study: design.Study, *, above: float | None, undefined_as: float | None) -> dict:
    """RESULTS/readings.json from the decided RESULTS/results.json (`tt_jax.study.readings`); returns it."""
    decided = Path(study.results) / "results.json"
    if not decided.is_file():
        raise ConfigError(f"{decided} does not exist: decide the study first (tt-jax study {study.folder})")
    result = json.loads(decided.read_text())
    numbers = dict(readings.study(result, above=above, undefined_as=undefined_as),
                   command=f"tt-jax study {study.folder} --readings"
                   + (f" --above {above:g}" if above is not None else "")
                   + (f" --undefined-as {undefined_as:g}" if undefined_as is not None else ""))
    common.write_results(Path(study.results), "readings", numbers)
    return numbers
