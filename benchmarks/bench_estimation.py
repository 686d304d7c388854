"""Load estimation, long runs: the three full studies, seed scatter, ideal sensors.

Not run by pytest. Prints one JSON object:

* ``studies``: the summaries of ``mass-accuracy``, ``identify-mu`` and
  ``slope`` (full versions; their JSON and plots go to ``--studies-dir``);
* ``seeds``: the mass error of each observer design at 2 and 5 kg on flat
  ground over ``--seeds`` noise seeds (mean ± std), with the default sensor
  errors and with ±10 % FSR gain errors;
* ``ideal``: the same designs with ideal sensors (no noise, bias, gain error,
  quantisation; no tare) at 2, 5 and 8 kg: the observer's own error.

    .venv/bin/python benchmarks/bench_estimation.py --out outputs/benchmarks/estimation.json
    .venv/bin/python benchmarks/bench_estimation.py --skip-studies --seeds 3
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
from _common import emit

from cartpush_drake import studies
from cartpush_drake.reporting.outputs import json_safe
from cartpush_drake.studies.common import (
    VARIANTS,
    StudyRun,
    analyse,
    pool_map,
    run_variants,
    study_scenario,
)

SCENARIO = "study_mass_accuracy.yaml"


def _case(args) -> dict:
    """One run: (label, load, seed, gain_range, ideal) -> the analysed record."""
    label, load, seed, gain, ideal = args
    run = StudyRun(label, SCENARIO, load, "flat", seed=seed, gain_error_range=gain)
    s = study_scenario(run)
    if ideal:
        from cartpush_drake.systems.encoders import EncoderConfig
        from cartpush_drake.systems.fsr_sensors import FsrSensorsConfig
        from cartpush_drake.systems.imu import ImuConfig

        s.sensors.fsr = FsrSensorsConfig()
        s.sensors.imu = ImuConfig()
        s.sensors.encoders = EncoderConfig()
        s.sensors.tare.enabled = False
    return analyse(run, s, run_variants(s))


def _stats(recs: list[dict]) -> dict:
    out = {}
    for v in VARIANTS:
        e = [r["variants"][v]["relative_error"] for r in recs
             if r["valid"] and v in r["variants"]]
        if e:
            out[v] = {"mean": float(np.mean(e)), "std": float(np.std(e, ddof=1))
                      if len(e) > 1 else 0.0, "max_abs": float(np.max(np.abs(e))), "n": len(e)}
    t90 = [r["kalman"]["t90_s"] for r in recs if r["valid"] and "kalman" in r]
    if t90:
        out["kalman_t90_s"] = {"mean": float(np.mean(t90)), "max": float(np.max(t90))}
    out["falls"] = sum(1 for r in recs if r["fell"])
    return out


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--studies-dir", type=Path, default=None,
                   help="where the full studies write (default: a temporary folder)")
    p.add_argument("--skip-studies", action="store_true")
    a = p.parse_args(argv)
    result: dict = {}
    if not a.skip_studies:
        base = a.studies_dir or Path(tempfile.mkdtemp(prefix="bench_estimation_"))
        summ = {}
        for name, fname in (("mass-accuracy", "mass_accuracy.json"),
                            ("identify-mu", "identify_mu.json"), ("slope", "slope.json")):
            studies.run_study(name, base / name)
            d = json.loads((base / name / fname).read_text())
            summ[name] = (d.get("summary") or
                          {k: d[k] for k in ("floors", "cases", "all_within_target") if k in d})
        result["studies"] = summ
        result["studies_dir"] = str(base)
    cases = []
    for load in (2.0, 5.0):
        for k in range(a.seeds):
            cases.append((f"seed_{load:g}kg_{k}", load, 200 + k, 0.0, False))
            cases.append((f"gain_{load:g}kg_{k}", load, 300 + k, 0.1, False))
    for load in (2.0, 5.0, 8.0):
        cases.append((f"ideal_{load:g}kg", load, 0, 0.0, True))
    recs = pool_map(_case, cases)
    by = {c[0]: r for c, r in zip(cases, recs, strict=True)}
    result["seeds"] = {
        f"{kind}_{load:g}kg": _stats([by[f"{kind}_{load:g}kg_{k}"] for k in range(a.seeds)])
        for kind in ("seed", "gain") for load in (2.0, 5.0)}
    result["ideal"] = {f"{load:g}kg": {v: by[f"ideal_{load:g}kg"]["variants"][v]
                                       ["relative_error"] for v in ("default", "paper_zc")}
                       for load in (2.0, 5.0, 8.0) if by[f"ideal_{load:g}kg"]["valid"]}
    return emit(json_safe(result), a.out)


if __name__ == "__main__":
    main(sys.argv[1:])
