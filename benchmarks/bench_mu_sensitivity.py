"""The estimate's and the compensation's sensitivity to a wrong mu (``fig8_auto``, full physics).

The robot is told ``robot.mu`` = f · C_rr for f in 0.7 … 1.3 while the plant
rolls with the nominal C_rr (0.07; the controller's own plant, realistic
sensors, the default robot side, the automatic trigger). Eq. (3) divides the
force rise by mu g, so the estimate scales as 1/f; the friction offset of the
ZMP reference is mu·m̂, which is then the push the observer saw whatever f,
while the load's inertia in the output matrix scales with m̂. Reports, per f,
the final estimate, its error against 1/f − 1, the final − no-load local ZMP
offset from the true CoP and the return time.

    python benchmarks/bench_mu_sensitivity.py [--out FILE]
"""

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

FACTORS = (0.7, 0.85, 1.0, 1.15, 1.3)
SCENARIO = "fig8_auto"


def run_one(factor: float) -> dict:
    from cartpush_drake.scenario import load_scenario
    from cartpush_drake.simulation import simulate

    s = load_scenario(SCENARIO)
    s.robot.mu = factor * s.floor.c_rr()
    m = simulate(s).metrics
    e = (m["events"] or [{}])[0]
    est, mass = m["mass_estimate_kg"], m["mass_true_kg"]
    final, before = m["zmp_offset_x_final_m"], m["zmp_offset_x_before_m"]
    return {"mu_factor": factor, "robot_mu": s.robot.mu, "plant_c_rr": m.get("plant_c_rr"),
            "mass_estimate_kg": est,
            "mass_error_rel": None if est is None else est / mass - 1.0,
            "expected_error_rel": 1.0 / factor - 1.0,
            "final_minus_no_load_mm": (None if final is None or before is None
                                       else 1e3 * (final - before)),
            "return_time_s": e.get("return_time_s"), "fell": m["fell"],
            "false_triggers": m["false_triggers"]}


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    with ProcessPoolExecutor(max_workers=2) as pool:
        rows = list(pool.map(run_one, FACTORS))
    out = {"scenario": SCENARIO, "rows": rows}
    text = json.dumps(out, indent=1)
    if a.out:
        a.out.write_text(text + "\n")
    print(text)
    return out


if __name__ == "__main__":
    main(sys.argv[1:])
