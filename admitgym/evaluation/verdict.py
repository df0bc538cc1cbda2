"""Is a profile tuned? The rule that keeps the main job from shipping a regression.

A profile declares its use: ``contact`` (stiff contact, Experiment II), ``hand`` (hand guiding, Experiment I)
or ``mixed`` (both). The declared use comes from the profile itself, the scenarios it was tuned on (its
provenance); a user may widen it (contact -> mixed: judge it on more) but never narrow it (mixed -> contact
would drop the scenario it may lose on): :func:`resolve_use`. It is called **tuned** only if, on every
scenario of its declared use:

0. evidence: the evaluation ran on the whole grid of the ``heldout`` context set
   (:func:`admitgym.evaluation.episodes.evaluate`: the grid x seeds on the held-out twins, common random numbers,
   geometric-mean ratios with 95 % bootstrap intervals over contexts; ``full_grid`` true, not a draw of its
   contexts), over at least :data:`MIN_CONTEXTS` contexts with at least :data:`MIN_REPLICATES` replicates each;
   fewer, a subset, or other contexts, and the intervals cannot carry the claim;
1. vibration (superiority): the upper bound of the 95 % interval of its vibration ratio to Table 1 is below 1
   (less vibration, beyond the noise);
2. responsiveness (non-inferiority, margin :data:`NONINFERIORITY_MARGIN` = 10 %): the upper bound of the
   95 % interval of its response ratio (contact: force IAE after first contact; hand: lag error against
   eq. (5)) is at most 1.10: not worse than Table 1 by more than 10 %, beyond the noise. (A lower bound at
   most 1 would pass a profile whose interval is wide enough, however slow it is.) Contact also needs the
   same non-inferiority of its impact ratio (``impact_ratio``: peak force change after contact over the
   steady change);
3. contact losses: its total over the evaluation is at most Table 1's on the same episodes;
4. violations (ticks at a torque cap): its total is at most Table 1's on the same episodes;
5. a schedule (a scheduled limiter) switches on |f| after the dead zone, so its evaluation counts only at the
   dead zone it is deployed with: each scenario's F (the paper's: contact 6 Nm, hand 28 Nm) must equal the
   profile's own (``dead_zone``, when given); otherwise the levels were judged on another |f|;
6. a scenario with several controlled joints (the six-joint circle) is judged joint by joint as well
   (:func:`admitgym.evaluation.episodes.joint_statistics`): on every joint, the upper bound of the 95 % interval of its
   vibration ratio and of its lag-error ratio to Table 1 is at most 1.10 (no joint worse than Table 1 beyond
   the margin), so that a shoulder's gain cannot hide a wrist's loss in the mean.

The ratios are to the reference of :func:`admitgym.evaluation.episodes.reference_params` (Table 1's limiter on the
profile's own admittance), so they judge the limiter alone. :func:`summary_lines` shows every scenario of the
results, the declared use's and the others.

Otherwise it is not tuned: the tools say so in one plain line, and the profile to deploy is Table 1.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

USES = {"contact": ("contact",), "hand": ("hand",), "mixed": ("contact", "hand"), "circle": ("circle",)}
TABLE1_PROFILE = "configs/profiles/paper-table1.yaml"
#: minimum evidence per scenario: held-out contexts, and replicates (twin, noise seed) of each
MIN_CONTEXTS = 20
MIN_REPLICATES = 3
#: the context set a verdict must be evaluated on
HELDOUT = "heldout"
#: non-inferiority margin of the response ratio: its CI upper bound must be <= 1 + margin
NONINFERIORITY_MARGIN = 0.10


def declared_use(scenarios: Iterable[str]) -> str:
    """The declared use of a profile tuned on ``scenarios``."""
    s = set(scenarios)
    for use, scen in USES.items():
        if s == set(scen):
            return use
    if s and s <= {"contact", "hand", "circle"}:
        return "mixed" if {"contact", "hand"} <= s else sorted(s)[0]
    raise ValueError(f"no declared use for scenarios {sorted(s)} (known uses: {sorted(USES)})")


def use_scenarios(use: str) -> tuple[str, ...]:
    """The scenarios a declared use is judged on."""
    if use not in USES:
        raise ValueError(f"declared use must be one of {sorted(USES)}, got {use!r}")
    return USES[use]


def resolve_use(declared: str, requested: str | None = None) -> str:
    """The use to judge a profile on: its ``declared`` use (from the scenarios it was tuned on), or the
    user's ``requested`` one if it widens it (covers every scenario of the declared use); a narrower or
    different use is a ValueError naming both."""
    own = set(use_scenarios(declared))
    if requested is None or requested == declared:
        return declared
    if not own <= set(use_scenarios(requested)):
        raise ValueError(
            f"--use {requested} would narrow the profile's declared use {declared} (tuned on "
            f"{', '.join(sorted(own))}); a use may only be widened (e.g. contact -> mixed), never narrowed"
        )
    return requested


def _evidence(s: str, row: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The evidence checks of one scenario's profile row."""
    cset = row.get("contexts_set")
    n_ctx = int(row.get("contexts", 0))
    reps = int(row.get("replicates", int(row.get("episodes", 0)) // max(n_ctx, 1)))
    full = bool(row.get("full_grid", False))
    return [
        {"scenario": s, "check": "the whole held-out grid", "value": full, "ok": full,
         "why": "not the whole held-out grid (the evaluation ran a draw of its contexts; run it without "
                "--episodes)"},
        {"scenario": s, "check": "evaluated on held-out contexts", "value": cset, "ok": cset == HELDOUT,
         "why": f"not evaluated on held-out contexts (context set: {cset or 'not recorded'})"},
        {"scenario": s, "check": f"enough evidence (>= {MIN_CONTEXTS} contexts x >= {MIN_REPLICATES} replicates)",
         "value": [n_ctx, reps], "ok": n_ctx >= MIN_CONTEXTS and reps >= MIN_REPLICATES,
         "why": f"not enough evidence: {n_ctx} contexts x {reps} replicates, the rule needs "
                f">= {MIN_CONTEXTS} x >= {MIN_REPLICATES}"},
    ]  # fmt: skip


def verdict(results: Mapping[str, Any], use: str, dead_zone: Iterable[float] | None = None) -> dict[str, Any]:
    """The rule of the module on an evaluation ``results`` (of :func:`admitgym.evaluation.episodes.evaluate`);
    ``dead_zone`` (Nm, per controlled joint) is the profile's own, for rule 5."""
    checks = []
    bound = 1.0 + NONINFERIORITY_MARGIN
    for s in use_scenarios(use):
        if s not in results or "intervals" not in results[s].get("profile", {}):
            raise ValueError(f"the evaluation has no {s!r} results for the profile; the declared use {use} needs them")
        row = results[s]["profile"]
        iv = row["intervals"]
        v, r = iv["vibration"], iv["response"]
        kind = row.get("response_kind", "response")
        checks += _evidence(s, row)
        checks += [
            {"scenario": s, "check": "vibration ratio CI high < 1", "value": v["ratio"],
             "ci": [v["ci_low"], v["ci_high"]], "ok": bool(v["ci_high"] < 1.0)},
            {"scenario": s, "check": f"{kind} ratio CI high <= {bound:.2f} (non-inferiority)", "value": r["ratio"],
             "ci": [r["ci_low"], r["ci_high"]], "ok": bool(r["ci_high"] <= bound)},
        ]  # fmt: skip
        if s == "contact":
            m = iv["impact_ratio"]
            checks.append(
                {"scenario": s, "check": f"impact_ratio ratio CI high <= {bound:.2f} (non-inferiority)",
                 "value": m["ratio"], "ci": [m["ci_low"], m["ci_high"]], "ok": bool(m["ci_high"] <= bound)}
            )  # fmt: skip
        checks += [
            {"scenario": s, "check": "extra contact losses <= 0", "value": iv["contact_losses"]["diff"],
             "ok": bool(iv["contact_losses"]["diff"] <= 0)},
            {"scenario": s, "check": "extra violations <= 0", "value": iv["violations"]["diff"],
             "ok": bool(iv["violations"]["diff"] <= 0)},
        ]  # fmt: skip
        for name, rows in sorted(row.get("intervals_joints", {}).items()):
            if name == "vibration_measured":
                continue  # reported beside the true figure, not judged (rule 1 judges the true torque too)
            for j, x in enumerate(rows):
                checks.append(
                    {"scenario": s, "check": f"joint {j} {name} ratio CI high <= {bound:.2f} (non-inferiority)",
                     "value": x["ratio"], "ci": [x["ci_low"], x["ci_high"]], "ok": bool(x["ci_high"] <= bound)}
                )  # fmt: skip
        if row.get("scheduled") and dead_zone is not None and row.get("dead_zone") is not None:
            own, ran = [float(x) for x in dead_zone], [float(x) for x in row["dead_zone"]]
            same = own == ran if len(own) == len(ran) else len(own) == 1 and all(x == own[0] for x in ran)
            checks.append(
                {"scenario": s, "check": "a schedule evaluated at its own dead zone", "value": [own, ran], "ok": same,
                 "why": f"the schedule's levels were evaluated after the scenario's dead zone F = {ran} Nm, but the "
                        f"profile runs at F = {own} Nm (evaluate it with --set sensor.dead_zone=..., or set its "
                        "dead_zone)"}
            )  # fmt: skip
    tuned = all(c["ok"] for c in checks)
    return {"use": use, "tuned": tuned, "checks": checks, "line": verdict_line(use, tuned, checks)}


def verdict_line(use: str, tuned: bool, checks: list[dict[str, Any]]) -> str:
    """One plain line."""
    if tuned:
        return f"TUNED: this profile is better than Table 1 on its declared use ({use}) on held-out contexts."
    heldout = all(c["ok"] for c in checks if c["check"] == "evaluated on held-out contexts")
    where = "on held-out contexts" if heldout else "on the contexts it was evaluated on"
    failed = "; ".join(
        f"{c['scenario']}: {c['why']}" if "why" in c else f"{c['scenario']}: {c['check']} fails ({_show(c)})"
        for c in checks
        if not c["ok"]
    )
    return (
        f"NOT TUNED: this profile is not better than Table 1 on its declared use ({use}) {where} "
        f"({failed}); deploy Table 1 ({TABLE1_PROFILE}) instead."
    )


def _show(c: Mapping[str, Any]) -> str:
    if "ci" in c:
        return f"{c['value']:.3f} [{c['ci'][0]:.3f}, {c['ci'][1]:.3f}]"
    return f"{c['value']:+.0f}"


def summary_lines(results: Mapping[str, Any], use: str) -> list[str]:
    """The result against Table 1, one line per scenario of ``results``: the declared use's first, then the
    others (marked: not judged), so a profile's result off its use shows next to its verdict."""
    own = use_scenarios(use)
    out = []
    for s in [*[s for s in own if s in results], *[s for s in results if s not in own]]:
        p = results[s].get("profile", {})
        if "intervals" not in p:
            continue
        iv = p["intervals"]
        v, r = iv["vibration"], iv["response"]
        tag = "" if s in own else " (not in the declared use: not judged)"
        impact = iv.get("impact_ratio")
        imp = (
            f"impact x{impact['ratio']:.3f} [{impact['ci_low']:.3f}, {impact['ci_high']:.3f}], "
            if (s == "contact" and impact)
            else ""
        )
        out.append(
            f"  {s}{tag}: vibration x{v['ratio']:.3f} [{v['ci_low']:.3f}, {v['ci_high']:.3f}], "
            f"{p.get('response_kind', 'response')} x{r['ratio']:.3f} [{r['ci_low']:.3f}, {r['ci_high']:.3f}], "
            f"{imp}contact losses {iv['contact_losses']['diff']:+.0f}, "
            f"violations {iv['violations']['diff']:+.0f} vs Table 1 "
            f"({p['contexts']} contexts, {p['episodes']} episodes)"
        )
        if (p.get("left_out") or {}).get("episodes"):
            from admitgym.evaluation.episodes import left_out_line

            out.append("  " + left_out_line(p["left_out"]).strip())
        for name, rows in sorted(p.get("intervals_joints", {}).items()):
            cells = ", ".join(
                f"{j}: x{x['ratio']:.3f} [{x['ci_low']:.3f}, {x['ci_high']:.3f}]" for j, x in enumerate(rows)
            )
            out.append(f"    {name} per joint: {cells}")
    return out
