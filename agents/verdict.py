"""Is a profile tuned? The rule that keeps the main job from shipping a regression.

A profile declares its use: ``contact`` (stiff contact, Experiment II), ``hand`` (hand guiding, Experiment I)
or ``mixed`` (both), from the scenarios it was tuned on. It is called **tuned** only if, on the held-out
evaluation (:func:`agents.evaluation.evaluate`: the full grid x seeds, common random numbers, geometric-mean
ratios with 95 % bootstrap intervals over contexts), on every scenario of its declared use:

1. vibration: the upper bound of the 95 % interval of its vibration ratio to Table 1 is below 1 (less
   vibration, beyond the noise);
2. responsiveness: the lower bound of the 95 % interval of its response ratio (contact: force settling time;
   hand: lag error against eq. (5)) is at most 1 (not worse beyond the noise);
3. contact losses: its total over the evaluation is at most Table 1's on the same episodes;
4. violations (ticks at a torque cap): its total is at most Table 1's on the same episodes.

Otherwise it is not tuned: the tools say so in one plain line, and the profile to deploy is Table 1.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

USES = {"contact": ("contact",), "hand": ("hand",), "mixed": ("contact", "hand"), "circle": ("circle",)}
TABLE1_PROFILE = "configs/profiles/paper-table1.yaml"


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
    if use not in USES:
        raise ValueError(f"declared use must be one of {sorted(USES)}, got {use!r}")
    return USES[use]


def verdict(results: Mapping[str, Any], use: str) -> dict[str, Any]:
    """The rule of the module on an evaluation ``results`` (of :func:`agents.evaluation.evaluate`)."""
    checks = []
    for s in use_scenarios(use):
        if s not in results or "intervals" not in results[s].get("profile", {}):
            raise ValueError(f"the evaluation has no {s!r} results for the profile; the declared use {use} needs them")
        iv = results[s]["profile"]["intervals"]
        v, r = iv["vibration"], iv["response"]
        kind = results[s]["profile"].get("response_kind", "response")
        checks += [
            {"scenario": s, "check": "vibration ratio CI high < 1", "value": v["ratio"],
             "ci": [v["ci_low"], v["ci_high"]], "ok": bool(v["ci_high"] < 1.0)},
            {"scenario": s, "check": f"{kind} ratio CI low <= 1", "value": r["ratio"],
             "ci": [r["ci_low"], r["ci_high"]], "ok": bool(r["ci_low"] <= 1.0)},
            {"scenario": s, "check": "extra contact losses <= 0", "value": iv["contact_losses"]["diff"],
             "ok": bool(iv["contact_losses"]["diff"] <= 0)},
            {"scenario": s, "check": "extra violations <= 0", "value": iv["violations"]["diff"],
             "ok": bool(iv["violations"]["diff"] <= 0)},
        ]  # fmt: skip
    tuned = all(c["ok"] for c in checks)
    return {"use": use, "tuned": tuned, "checks": checks, "line": verdict_line(use, tuned, checks)}


def verdict_line(use: str, tuned: bool, checks: list[dict[str, Any]]) -> str:
    """One plain line."""
    if tuned:
        return f"TUNED: this profile is better than Table 1 on its declared use ({use}) on held-out contexts."
    failed = "; ".join(f"{c['scenario']}: {c['check']} fails ({_show(c)})" for c in checks if not c["ok"])
    return (
        f"NOT TUNED: this profile is not better than Table 1 on its declared use ({use}) on held-out contexts "
        f"({failed}); deploy Table 1 ({TABLE1_PROFILE}) instead."
    )


def _show(c: Mapping[str, Any]) -> str:
    if "ci" in c:
        return f"{c['value']:.3f} [{c['ci'][0]:.3f}, {c['ci'][1]:.3f}]"
    return f"{c['value']:+.0f}"


def summary_lines(results: Mapping[str, Any], use: str) -> list[str]:
    """The held-out result against Table 1 on the declared use, one line per scenario."""
    out = []
    for s in use_scenarios(use):
        p = results[s]["profile"]
        iv = p["intervals"]
        v, r = iv["vibration"], iv["response"]
        out.append(
            f"  {s}: vibration x{v['ratio']:.3f} [{v['ci_low']:.3f}, {v['ci_high']:.3f}], "
            f"{p.get('response_kind', 'response')} x{r['ratio']:.3f} [{r['ci_low']:.3f}, {r['ci_high']:.3f}], "
            f"contact losses {iv['contact_losses']['diff']:+.0f}, "
            f"violations {iv['violations']['diff']:+.0f} vs Table 1 "
            f"({p['contexts']} contexts, {p['episodes']} episodes)"
        )
    return out
