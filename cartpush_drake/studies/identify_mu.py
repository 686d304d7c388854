"""identify-mu (the paper's Fig. 3): the rolling coefficient by least squares.

Three runs with known loads per floor (flat, carpet); mu from a least-squares
fit of the observed force rise ``ΔF̂_i`` against ``m_i (mu g + ā_i)`` (instead of
the paper's choice by eye), its standard error, and the paper's Fig. 3
(estimated mass against mu for the three runs). Writes ``identify_mu.json``
and ``identify_mu.png``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cartpush_drake.dynamics import GRAVITY
from cartpush_drake.studies.common import TARGET_MU_REL, StudyRun, pool_map, run_mass_case


def fit_mu(masses, delta_forces, accelerations, g: float = GRAVITY) -> tuple[float, float]:
    """Least-squares mu from ``ΔF_i = m_i (mu g + a_i)``: ``(mu, standard error)``.

    Minimises ``Σ (ΔF_i − m_i a_i − mu g m_i)²``; the standard error is
    ``σ / (g √Σ m_i²)`` with ``σ² = RSS/(n − 1)``.
    """
    m = np.asarray(masses, float)
    y = np.asarray(delta_forces, float) - m * np.asarray(accelerations, float)
    x = g * m
    mu = float(x @ y / (x @ x))
    n = len(m)
    rss = float(np.sum((y - mu * x) ** 2))
    se = math.sqrt(rss / (n - 1)) / math.sqrt(float(x @ x)) if n > 1 else math.nan
    return mu, se


#: The JSON file the study writes.
JSON_NAME = "identify_mu.json"


def run(quick: bool = False) -> tuple[dict, dict]:
    """Fig. 3: mu by least squares on three known loads per floor."""
    f = "study_identify_mu.yaml"
    if quick:
        cases = {"flat": [3.0, 5.0], "carpet": []}
    else:
        # the carpet's larger drag limits the load the walk can take (falls above ~3 kg)
        cases = {"flat": [3.0, 5.0, 7.0], "carpet": [1.0, 2.0, 3.0]}
    runs = [StudyRun(f"{fl}_{m:g}kg", f, m, fl, seed=int(70 + 10 * i + m), quick=quick)
            for i, (fl, ms) in enumerate(cases.items()) for m in ms]
    results = [r for r, _ in pool_map(run_mass_case, runs, desc="identify-mu")]
    floors = {}
    for fl, ms in cases.items():
        if not ms:
            continue
        rs = [r for r in results if r["floor"] == fl and r["valid"]]
        mu_true = rs[0]["mu"] if rs else (0.15 if fl == "carpet" else 0.07)
        entry = {"mu_true": mu_true, "runs": [], "fell": [r["label"] for r in results
                                                         if r["floor"] == fl
                                                         and not r["valid"]]}
        if len(rs) >= 2:
            mass = [r["mass_true_kg"] for r in rs]
            dF = [r["force_estimate_after_N"] - r["force_estimate_before_N"] for r in rs]
            dFt = [r["force_true_after_N"] - r["force_true_before_N"] for r in rs]
            acc = [0.0] * len(rs)  # steady walk (see the module doc)
            mu, se = fit_mu(mass, dF, acc)
            mu_t, se_t = fit_mu(mass, dFt, acc)
            entry.update(mu_fit=mu, mu_standard_error=se,
                         mu_relative_error=(mu - mu_true) / mu_true,
                         within_target=abs(mu - mu_true) <= TARGET_MU_REL * mu_true,
                         mu_fit_on_true_push=mu_t, mu_standard_error_true_push=se_t)
            entry["runs"] = [{"label": r["label"], "mass_true_kg": r["mass_true_kg"],
                              "delta_force_estimate_N": d, "delta_force_true_N": dt,
                              "acc_used_mps2": a, "seed": r["seed"]}
                             for r, d, dt, a in zip(rs, dF, dFt, acc, strict=True)]
        floors[fl] = entry
    out = {"study": "identify-mu", "quick": quick, "scenario": f,
           "definitions": {
               "fit": "least squares on dF_i = m_i (mu g + a_i), a_i = 0 (whole-step "
                      "windows of a steady walk), dF the observer's "
                      "window-mean force rise (default design), m_i the known loads; "
                      "standard error sigma/(g sqrt(sum m_i^2)), sigma^2 = RSS/(n-1)",
               "target": f"|mu_fit - mu_true| <= {TARGET_MU_REL:g} mu_true"},
           "floors": floors,
           "all_within_target": bool(floors) and all(e.get("within_target", False)
                                                     for e in floors.values())}
    return out, {}


def plot(out: dict, extra: dict, folder: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    floors = out["floors"]
    fig, axes = plt.subplots(1, max(1, len(floors)), figsize=(5.5 * max(1, len(floors)), 4.2),
                             squeeze=False)
    for ax, (fl, e) in zip(axes[0], floors.items(), strict=False):
        mus = np.linspace(0.3 * e["mu_true"], 2.0 * e["mu_true"], 200)
        for r in e["runs"]:
            m_hat = r["delta_force_estimate_N"] / (mus * GRAVITY + r["acc_used_mps2"])
            line, = ax.plot(mus, m_hat, label=f"{r['mass_true_kg']:g} kg run")
            ax.axhline(r["mass_true_kg"], color=line.get_color(), ls=":", lw=0.8)
        if "mu_fit" in e:
            ax.axvline(e["mu_fit"], color="k", lw=1.2,
                       label=f"LS fit mu = {e['mu_fit']:.4f} ± {e['mu_standard_error']:.4f}")
        ax.axvline(e["mu_true"], color="tab:red", ls="--", lw=1.0,
                   label=f"true mu = {e['mu_true']:g}")
        ax.set_xlabel("mu [-]")
        ax.set_ylabel("estimated mass [kg]")
        ax.set_title(f"Fig. 3: {fl} floor")
        ax.set_ylim(0, 1.6 * max([r["mass_true_kg"] for r in e["runs"]] + [1.0]))
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(folder / "identify_mu.png", dpi=110)
    plt.close(fig)
