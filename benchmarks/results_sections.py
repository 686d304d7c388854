"""RESULTS sections made from benchmark outputs (not a benchmark itself).

Each function turns one benchmark's JSON output into the entry of
``results.json`` that ``make_results.py`` renders: ``title``, ``order``,
``measured``, ``recorded``, ``conditions`` and ``blocks`` (tables computed from
the runs, never typed in). ``run_benchmarks.py`` calls them for the outputs
that exist.
"""

from __future__ import annotations

import datetime

#: What every section of the default robot-side configuration says about it.
DEFAULT_CONFIGURATION = ("the default robot-side configuration (`profile: default`: the "
                         "change detector with the rolling gate, per-side scatter, "
                         "provisional first steps of each side and blend step, the pair "
                         "test at 2.5 sigma, fault detection, the measured vertical "
                         "load; the scheduler re-targeted on every change; the measured-ZMP "
                         "trim per support foot)")
REALISTIC_SENSORS = ("realistic (the `nao` preset: FSR noise 0.3 N, one FSR +1 N, 0.025 N "
                     "quantisation, in-air tare; IMU noise and tilt bias; 12-bit encoders)")
#: The sensors of the robustness study's plant.
HELD_OUT_SENSORS = REALISTIC_SENSORS + ", FSR/IMU one tick late, FSR non-linearity and hysteresis"


def _measured(drake: str) -> str:
    return f"{datetime.date.today().isoformat()}, drake {drake}"


def _pct(x) -> str:
    return "–" if x is None else f"{100 * x:+.1f} %".replace("-", "−")


def _num(x, fmt="{:.2f}") -> str:
    return "–" if x is None else fmt.format(x).replace("-", "−")


def events_section(out: dict, drake: str) -> dict:
    """``load_events`` from ``bench_events.py``'s output."""
    rows = []
    for name, r in out["scenarios"].items():
        evs = r["events"] or [None]
        for i, e in enumerate(evs):
            first = i == 0
            if e is None:
                rows.append([f"`{name}`", "–", "–", "–", "–", "–", "–", "–",
                             "yes" if r["fell"] else "no", _num(r["realtime_factor"])])
                continue
            m, est = e["mass_kg"], e["estimate_kg"]
            err = ("–" if est is None else f"{est - m:+.2f} kg" if m == 0
                   else _pct(est / m - 1.0))
            rows.append([f"`{name}`" if first else "", f"{e['time_s']:g} s", f"{m:g}",
                         _num(est, "{:.3f}"), err.replace("-", "−"),
                         _num(e["detection_time_s"]), _num(e["trigger_time_s"]),
                         _num(e["return_time_s"]),
                         ("yes" if r["fell"] else "no") if first else "",
                         _num(r["realtime_factor"]) if first else ""])
    s = out["summary"]
    text = (f"{s['n_events']} events: the local ZMP back within 3 mm of its no-load value "
            f"{_num(s['return_time_s_median'])} s after the event at the median, at most "
            f"{_num(s['return_time_s_max'])} s (never back: "
            f"{', '.join(s['returns_never']) or 'none'}); every estimate within 8 % or "
            f"0.25 kg: {'yes' if s['all_estimates_within_8pct_or_0.25kg'] else 'no'}; every "
            f"event detected: {'yes' if s['detected_all'] else 'no'}; false triggers "
            f"{s['false_triggers_total']} (the 60 s empty walk: {s['empty_walk_triggers']}); "
            f"falls: {', '.join(s['falls']) or 'none'}.")
    return {
        "title": "Loads that come and go (`benchmarks/bench_events.py`, `diagrams/events/`)",
        "order": 30, "measured": _measured(drake),
        "recorded": "benchmarks/bench_events.py (make bench)",
        "conditions": {"sensors": REALISTIC_SENSORS,
                       "mass_source": "estimated (the change detector)",
                       "plant": "the controller's own model (no `plant:` realism)",
                       "configuration": DEFAULT_CONFIGURATION,
                       "seeds": "each scenario's own random_seed"},
        "blocks": [{"table": {"columns": ["scenario", "event", "load [kg]", "estimate [kg]",
                                          "error", "detected [s]", "triggered [s]",
                                          "return [s]", "fell", "RTF"], "rows": rows}},
                   {"text": text}],
    }


def faults_section(out: dict, drake: str) -> dict:
    """``faults`` from ``bench_faults.py``'s output."""
    rows = []
    for name, r in out["scenarios"].items():
        e = (r["events"] or [{}])[0]
        found = "; ".join(f"{f['sensor']} {f.get('kind', '')} at {f['time_s']:.2f} s"
                          for f in (r["faults_detected"] or [])) or "—"
        est, m = e.get("estimate_kg"), e.get("mass_kg")
        rows.append([f"`{name}`", found, _num(e.get("detection_time_s")),
                     "–" if est is None else f"{est:.2f} kg ({_pct(est / m - 1.0)})",
                     _num(e.get("return_time_s")), str(r["false_triggers"]),
                     "yes" if r["fell"] else "no"])
    s = out["summary"]
    text = (f"Every estimate within 10 %: {'yes' if s['all_within_10pct'] else 'no'}; "
            f"every injected fault found: {'yes' if s['all_injected_found'] else 'no'}; "
            f"false triggers {s['false_triggers_total']}; falls: "
            f"{', '.join(s['falls']) or 'none'}. The return is the time from the load "
            "until the local ZMP stays within 3 mm of its no-load value.")
    return {
        "title": "Sensor faults and the automatic Fig. 8 (`benchmarks/bench_faults.py`, "
                 "`diagrams/faults/`, `fig8_auto`)",
        "order": 70, "measured": _measured(drake),
        "recorded": "benchmarks/bench_faults.py (make bench)",
        "conditions": {"sensors": REALISTIC_SENSORS + ", with the faults of "
                                  "diagrams/faults/*.yaml",
                       "mass_source": "estimated (the change detector), 5 kg at 7.65 s",
                       "plant": "the controller's own model (no `plant:` realism)",
                       "configuration": DEFAULT_CONFIGURATION,
                       "seeds": "each scenario's own random_seed"},
        "blocks": [{"table": {"columns": ["scenario", "faults found", "load detected [s]",
                                          "final estimate", "return [s]", "false triggers",
                                          "fell"], "rows": rows}},
                   {"text": text}],
    }


def _held_out_plant(out: dict) -> str:
    """The plant condition of a held-out study's tables."""
    how = ("the known load compensated" if out.get("identify_compensated")
           else "no compensation")
    return ("the realistic plant (`plant: {preset: realistic}`: link masses ±10 % and CoMs "
            "±5 mm, NAO servos with rotor inertia, friction and gearbox play, sensor latency, "
            "FSR gain errors ±10 % and the 25 N range, plate soles, casters, a handle spring, "
            "the drag law with breakaway, load and speed terms) on an unknown floor: run k on "
            "floor k mod 10 (`plant.floor_seed` 7000 + k mod 10, the cart's rolling "
            "coefficient drawn ±30 % from it); the robot's `robot.mu` is that floor's own "
            "identification (least squares on the observer's force rise with known loads, "
            f"{how}, tuning seeds" + (
                "; refined: scaled by the least-squares ratio of the robot's own estimates "
                "to the same known loads put on unannounced, tuning seeds)"
                if out.get("identify_refined") else ")"))


def _inf(x, fmt="{:.2f}", scale=1.0) -> str:
    """A held-out figure: "∞" for the JSON's "inf" (a failure counted), "–" for none."""
    if x == "inf":
        return "∞"
    return _num(None if x is None else scale * x, fmt)


def _apct(x) -> str:
    """An absolute relative figure as a percentage ("∞" when it counts a failure)."""
    return "∞" if x == "inf" else _pct(x).lstrip("+")


def _seeds(seeds: list) -> str:
    return ", ".join(str(s) for s in seeds) if seeds else "none"


def _seed_ranges(used: list) -> str:
    """``[5000, 5001, 5002, 5100]`` as "5000–5002, 5100"."""
    out, run = [], []
    for x in sorted(used):
        if run and x == run[-1] + 1:
            run.append(x)
            continue
        if run:
            out.append(f"{run[0]}–{run[-1]}" if len(run) > 1 else str(run[0]))
        run = [x]
    if run:
        out.append(f"{run[0]}–{run[-1]}" if len(run) > 1 else str(run[0]))
    return ", ".join(out)


def robustness_section(out: dict, drake: str) -> dict:
    """``robustness`` from ``bench_robustness.py``'s output (the held-out study's JSON)."""
    refined = bool(out.get("identify_refined"))
    rows, details = [], []
    for e in out["loads"]:
        causes = "; ".join(f"{c.replace('_', ' ')} {v['n']} ({_seeds(v['seeds'])})"
                           for c, v in e["failures_by_cause"].items() if v["n"])
        rows.append([f"{e['mass_kg']:g} kg", str(e["n"]),
                     f"{e['failures']}" + (f": {causes}" if causes else ""),
                     _apct(e["mass_error_rel_median"]), _apct(e["mass_error_rel_p90"]),
                     _apct(e["first_estimate_error_rel_median"]),
                     _num(e["false_triggers_per_10_runs"], "{:.1f}"),
                     _inf(e["return_time_s_median"]), _inf(e["return_time_s_p90"]),
                     _inf(e["cop_margin_min_m_over_successes"], "{:.2f}", 1e3),
                     "yes" if e["cop_margin_5mm_every_success"] else "no"])
        for f in e["failure_details"]:
            what = ", ".join(f["causes"]).replace("_", " ")
            at = (f", fell at {f['fall_time_s']:.2f} s" if f.get("fall_time_s") is not None
                  else "")
            ft = (f", false triggers at {', '.join(f'{x:.2f}' for x in f['false_trigger_times_s'])}"
                  " s" if f.get("false_trigger_times_s") else "")
            details.append(f"{e['mass_kg']:g} kg, seed {f['seed']} (floor {f['floor']}, load "
                           f"phase {f['load_phase']:.2f}): {what}{at}{ft}")
    floor_rows = [[str(f["floor"]), str(f["floor_seed"]), _num(f["plant_c_rr"], "{:.4f}"),
                   (_num(f["mu_identified"], "{:.4f}") + (
                       f" ± {f['mu_standard_error']:.4f}" if f.get("mu_standard_error")
                       else "")),
                   _pct(f["mu_error_rel"]), _num(f["mu_from_true_push"], "{:.4f}")]
                  + ([_num(f.get("mu_force_rise"), "{:.4f}"), _num(f.get("refine_ratio"), "{:.3f}")]
                     if refined else [])
                  for f in out["floors"]]
    t = out["targets"]
    met = ", ".join(f"{k.replace('_', ' ')}: {'met' if v else 'NOT met'}" for k, v in t.items())
    split = out["seed_split"]
    per_load = "; ".join(
        f"{e['mass_kg']:g} kg: {_seed_ranges([r['seed'] for r in e['runs']])}"
        for e in out["loads"])
    return {
        "title": "Robustness, held out (`cartpush-drake study robustness`)",
        "order": 40, "measured": _measured(drake),
        "recorded": "benchmarks/bench_robustness.py (make bench)",
        "conditions": {"sensors": HELD_OUT_SENSORS,
                       "mass_source": "estimated (the change detector triggers the "
                                      "compensation); the load at a time drawn uniformly over "
                                      "one gait cycle (two steps) from 7.65 s",
                       "plant": _held_out_plant(out),
                       "configuration": DEFAULT_CONFIGURATION + "; 2 cm steps, ZMP 30 mm "
                                        "ahead, hands 0.229 m high",
                       "seeds": f"reporting seeds only ({out['seeds']} per load: {per_load}); "
                                f"the floors' identification on tuning seeds "
                                f"{_seed_ranges(split['tuning_used'])}. "
                                + split["chosen_on_tuning"]},
        "blocks": [{"table": {"columns": ["load", "n", "failures (cause: seeds)",
                                          "mass error median (abs.)", "p90",
                                          "first estimate error median (abs.)",
                                          "false triggers / 10 runs", "return median [s]",
                                          "return p90 [s]", "true-CoP margin min [mm]",
                                          "every success ≥ 5 mm"],
                              "rows": rows}},
                   {"text": "A run fails if it fell, if it is not `success` (the true CoP "
                            "outside the hull of the touching contact points for more than "
                            "0.05 s), if the local ZMP never returns or if it has a false "
                            "trigger; every statistic counts every run, a missing error or "
                            "return as ∞ (so a p90 of ∞: more than 10 % of the runs without "
                            "one). The mass error is the last estimate's, the return the time "
                            "from the load until the true CoP's local deviation stays within "
                            "3 mm of the no-load value; the CoP margin is over the successes."
                            f" Targets: {met}."},
                   {"text": "Failures: " + ("; ".join(details) if details else "none") + "."},
                   {"text": "A foot on an edge of its contacts (true-CoP margin below 1 mm, "
                            "e.g. at heel strike or toe-off; a margin of 0 there), the "
                            "longest stretch: " + "; ".join(
                                f"{e['mass_kg']:g} kg {_num(e.get('cop_edge_longest_s_max'))} s"
                                for e in out["loads"]) + "."},
                   {"text": "The floors and the robot's identification of each (" + (
                       "mu the observer's force-rise fit scaled by the refinement's ratio "
                       "of the robot's own estimates to the known loads; the force-rise "
                       "fit on the true push, the force-rise fit itself and the ratio in "
                       "the last columns):" if refined else
                       "mu from the observer's force rise; the last column the same fit on "
                       "the true push):")},
                   {"table": {"columns": ["floor", "floor_seed", "plant C_rr (true)",
                                          "mu identified", "error", "fit on the true push"]
                              + (["force-rise fit", "refinement ratio"] if refined else []),
                              "rows": floor_rows}}],
    }


def events_study_section(out: dict, drake: str) -> dict:
    """``events_study`` from ``bench_events_study.py``'s output (``study events``)."""
    def row(name, s, n_runs):
        return [name, str(n_runs), str(s["events"]), _inf(s["return_time_s_median"]),
                _inf(s["return_time_s_p90"]), str(len(s["never_returned"])),
                _apct(s["first_estimate_error_rel_median"]),
                _num(None if s["first_estimate_within_20pct_fraction"] is None
                     else 100 * s["first_estimate_within_20pct_fraction"], "{:.0f} %"),
                _inf(s["first_estimate_delay_s_median"]), str(s["false_triggers"]),
                str(len(s["falls"]))]

    rows = [row(f"`{k}`", s, s["runs"]) for k, s in out["by_kind"].items()]
    rows.append(row("**all**", out["summary"], out["n_runs"]))
    t = out["targets"]
    met = ", ".join(f"{k.replace('_', ' ')}: {'met' if v else 'NOT met'}" for k, v in t.items())
    s = out["summary"]
    r = out["ranges"]
    split = out["seed_split"]
    falls = "; ".join(f"seed {f['seed']} ({f['kind']}) at {f['fall_time_s']:.2f} s"
                      for f in s["falls"]) or "none"
    never = ", ".join(s["never_returned"]) or "none"
    plant = _held_out_plant(out) if out["realistic_plant"] else (
        "the controller's own model (no `plant:` realism), the files' mu")
    return {
        "title": "Loads that come and go, held out (`cartpush-drake study events`)",
        "order": 35, "measured": _measured(drake),
        "recorded": "benchmarks/bench_events_study.py (make bench)",
        "conditions": {"sensors": REALISTIC_SENSORS,
                       "mass_source": "estimated (the change detector; the scheduler "
                                      "re-targeted on every change); a loaded start's "
                                      "calibration walked with a tuning seed",
                       "plant": plant,
                       "configuration": DEFAULT_CONFIGURATION + "; each kind's walk and floor "
                                        "kind from its `diagrams/events/` file",
                       "seeds": f"reporting seeds only ({_seed_ranges(split['reporting_used'])}"
                                f"); identification and calibration walks on tuning seeds "
                                f"{_seed_ranges(split['tuning_used'])}. "
                                + split["chosen_on_tuning"]},
        "blocks": [{"text": f"{out['n_runs']} runs cycling through the kinds of "
                            f"`diagrams/events/`, each drawn from its seed: loads "
                            f"{r['mass_kg'][0]:g}–{r['mass_kg'][1]:g} kg (carpet "
                            f"{r['carpet_mass_kg'][0]:g}–{r['carpet_mass_kg'][1]:g} kg; two "
                            f"loads {r['two_loads_first_kg'][0]:g}–"
                            f"{r['two_loads_first_kg'][1]:g} kg, then "
                            f"{r['two_loads_added_kg'][0]:g}–{r['two_loads_added_kg'][1]:g} kg "
                            f"more), at {r['t0_s']:g} s plus 0–3 s (every phase of the gait "
                            f"cycle; mid-step: 25–75 % of a step), the second event "
                            f"{r['gap_s'][0]:g}–{r['gap_s'][1]:g} s later, ramps "
                            f"{r['ramp_s'][0]:g}–{r['ramp_s'][1]:g} s, drops "
                            f"{100 * r['drop_height_m'][0]:g}–{100 * r['drop_height_m'][1]:g} "
                            f"cm; {r['after_s']:g} s walked after the last event."},
                   {"table": {"columns": ["kind", "runs", "events", "return median [s]",
                                          "return p90 [s]", "never back",
                                          "first estimate error median (abs.)",
                                          "first estimate within 20 %",
                                          "first estimate after [s], median",
                                          "false triggers", "falls"], "rows": rows}},
                   {"text": "The return is the time from the event until the true CoP's "
                            "local deviation stays within 3 mm of the no-load value (∞: "
                            "never, counted in the median and p90); the first estimate's "
                            "error is relative to the load after the event (a removal: to "
                            f"the load removed). Targets: {met}. Never back: {never}. "
                            f"Falls: {falls}."}] + _floors_text(out),
    }


def _floors_text(out: dict) -> list[dict]:
    """A text block of a held-out study's floors (each surface and floor: the
    robot's mu and the refinement's ratio, or why the refinement was
    rejected), when the study refined its floors' fits; else none."""
    if not out.get("identify_refined") or not out.get("floors"):
        return []
    parts, rejected = [], []
    for f in out["floors"]:
        name = f"{f.get('surface', 'flat')} {f['floor']}"
        mu = _num(f["mu_identified"], "{:.4f}")
        if f.get("refine_rejected"):
            parts.append(f"{name}: {mu} (force-rise fit, refinement rejected)")
            rejected.append(f"{name}: {f['refine_rejected']}")
        elif f.get("refine_ratio") is not None:
            parts.append(f"{name}: {mu} (×{f['refine_ratio']:.3f})")
        else:
            parts.append(f"{name}: {mu} (force-rise fit, no valid refinement run)")
    text = ("The floors' mu as the robot used it (the force-rise fit times the refinement's "
            "ratio): " + "; ".join(parts) + ".")
    if rejected:
        text += " Rejected refinements: " + "; ".join(rejected) + "."
    return [{"text": text}]


def _mm(x) -> str:
    return _num(None if x is None else 1e3 * x)


def scenarios_section(out: dict, drake: str) -> dict:
    """``scenario_files`` from ``bench_scenarios.py``'s output."""
    from cartpush_drake.scenario import load_scenario

    rows = []
    for name, r in out.items():
        m = r["metrics"]
        s = load_scenario(name)
        rows.append([f"`{name}`", s.profile, "ideal" if s.sensors.fsr.noise_std == 0 else
                     "realistic", "yes" if m["fell"] else "no", _num(m.get("fall_time_s")),
                     _num(r["walked_m"], "{:.3f}"), _num(r["torso_tilt_max_deg"]),
                     _mm(r.get("shift_x_m")), _mm(m.get("predicted_zmp_offset_x_hand_m")),
                     _mm(r.get("final_minus_before_x_m")), _num(m.get("trigger_time_s")),
                     _num(r.get("zmp_return_time_s")), _num(m.get("mass_estimate_kg")),
                     _num(m.get("realtime_factor"))])
    return {
        "title": "Scenario files (`benchmarks/bench_scenarios.py`)",
        "order": 10, "measured": _measured(drake),
        "recorded": "benchmarks/bench_scenarios.py (make bench)",
        "conditions": {"sensors": "per row (realistic: " + REALISTIC_SENSORS + ")",
                       "mass_source": "estimated in every compensated run",
                       "plant": "the controller's own model (no `plant:` realism)",
                       "configuration": "per row: `profile: paper` (the paper's Fig. 8 "
                                        "protocol, the manual trigger at T0 + 5 s) or "
                                        + DEFAULT_CONFIGURATION,
                       "seeds": "each scenario's own random_seed"},
        "blocks": [{"table": {"columns": ["scenario", "profile", "sensors", "fell", "at [s]",
                                          "walked [m]", "tilt max [°]", "shift x [mm]",
                                          "pred. z_hand [mm]", "final − before [mm]",
                                          "triggered [s]", "return [s]", "mass est. [kg]",
                                          "RTF"], "rows": rows}},
                   {"text": "\"shift\" = the local ZMP x over the loaded steps before the "
                            "trigger minus its no-load value; \"pred. z_hand\" = "
                            "−mu·m·z_hand/M_c; \"final − before\" = the last 4 whole steps "
                            "against the no-load value; \"return\" = from the trigger until "
                            "the mean local ZMP x of every whole step stays within 3 mm of "
                            "the no-load value."}],
    }


def _rel(v: dict | None) -> str:
    return "–" if not v or v.get("relative_error") is None else _pct(v["relative_error"])


def _abs_pct(summary: dict, name: str) -> str:
    return _pct(summary[f"{name}_max_abs_relative_error"]).lstrip("+")


def studies_section(out: dict, drake: str) -> dict:
    """``mass_accuracy`` from ``bench_studies.py``'s output (mass-accuracy,
    identify-mu and slope)."""
    rows = []
    for r in out["mass_accuracy"]["runs"]:
        if r["fell"] or not r.get("valid", True):
            rows.append([r["label"], f"{r['mass_true_kg']:g}",
                         f"fell at {r['fall_time_s']:.2f} s" if r["fell"] else "invalid"]
                        + [""] * 6)
            continue
        v = r["variants"]
        est = r["mass_estimate_kg"]
        t90 = r.get("kalman", {}).get("t90_s")
        rows.append([r["label"], f"{r['mass_true_kg']:g}",
                     f"{est:.3f} ({_rel(v['default'])})".replace("-", "−"),
                     _num(r.get("mass_estimator_output_kg"), "{:.3f}"), _rel(v["no_tare"]),
                     _rel(v["paper_zc"]), _rel(v["uncalibrated"]), _rel(v["fsr_weight"]),
                     _num(t90)])
    s = out["mass_accuracy"]["summary"]
    mu_rows = [[name, f"{f['mu_fit']:.4f} ± {f['mu_standard_error']:.4f}", f"{f['mu_true']:g}"]
               for name, f in out["identify_mu"]["floors"].items()]
    slope_rows = [[c["label"], _num(c["force_measured_N"], "{:.3f}"),
                   _num(c["force_predicted_N"], "{:.3f}")] for c in out["slope"]["cases"]]
    return {
        "title": "Load estimation (`cartpush-drake study mass-accuracy`, `identify-mu`, `slope`)",
        "order": 20, "measured": _measured(drake),
        "recorded": "benchmarks/bench_studies.py (make bench)",
        "conditions": {"sensors": REALISTIC_SENSORS + "; ±10 % FSR gain errors in the "
                                  "*_gain10 rows",
                       "mass_source": "estimated by the observer and estimator, not fed back "
                                      "(mass-accuracy: `scheduler.trigger: none`); identify-mu "
                                      "and slope: known loads",
                       "plant": "the controller's own model (no `plant:` realism)",
                       "configuration": DEFAULT_CONFIGURATION + "; mass-accuracy: the 8 kg "
                                        "gait (ZMP reference +30 mm, hands 0.229 m, 2 cm "
                                        "steps), flat (mu 0.07) and carpet (mu 0.15)",
                       "seeds": "the study scenarios' own random_seed per run"},
        "blocks": [
            {"text": "\"default\" = the study's offline estimate from the default observer's "
                     "push (hand-height moment balance, in-air tare, the empty-cart "
                     "baseline; whole-step windows, ΔF̄/(mu g)); \"in-loop\" = the "
                     "diagram's estimator output; the other columns are the comparison "
                     "observers run in the same simulation (relative errors)."},
            {"table": {"columns": ["run", "true [kg]", "default [kg]", "in-loop [kg]",
                                   "no tare", "paper Z_c", "uncalibrated", "FSR sum as N",
                                   "Kalman t90 [s]"], "rows": rows}},
            {"text": f"Flat 2–8 kg: largest |error| {_abs_pct(s, 'flat_default')}; "
                     f"with ±10 % gain errors {_abs_pct(s, 'flat_gain10')}; "
                     f"Kalman t90 at most {_num(s['kalman_t90_s_max'])} s; falls: "
                     f"{', '.join(s['falls']) or 'none'} (no compensation)."},
            {"text": "identify-mu (least squares over three runs with known loads):"},
            {"table": {"columns": ["floor", "fitted mu", "true mu"], "rows": mu_rows}},
            {"text": "slope (2 kg on the cart, the cart on the ramp, the feet level):"},
            {"table": {"columns": ["case", "measured push [N]", "predicted [N]"],
                       "rows": slope_rows}},
        ],
    }


def mu_sensitivity_section(out: dict, drake: str) -> dict:
    """``mu_sensitivity`` from ``bench_mu_sensitivity.py``'s output."""
    rows = [[f"{r['mu_factor']:g} ({r['robot_mu']:.4f})",
             "–" if r["mass_estimate_kg"] is None else f"{r['mass_estimate_kg']:.2f} kg",
             _pct(r["mass_error_rel"]), _pct(r["expected_error_rel"]),
             _num(r["final_minus_no_load_mm"], "{:+.2f}"), _num(r["return_time_s"]),
             str(r["false_triggers"]), "yes" if r["fell"] else "no"]
            for r in out["rows"]]
    return {
        "title": "Sensitivity to a wrong mu (`benchmarks/bench_mu_sensitivity.py`, "
                 f"`{out['scenario']}`)",
        "order": 72, "measured": _measured(drake),
        "recorded": "benchmarks/bench_mu_sensitivity.py (make bench)",
        "conditions": {"sensors": REALISTIC_SENSORS,
                       "mass_source": "estimated (the change detector), 5 kg at 7.65 s",
                       "plant": "the controller's own model, C_rr 0.07; the robot is told "
                                "robot.mu = factor × 0.07",
                       "configuration": DEFAULT_CONFIGURATION,
                       "seeds": "the scenario's own random_seed"},
        "blocks": [{"table": {"columns": ["mu factor (robot.mu)", "final estimate", "error",
                                          "1/factor − 1", "final − no-load ZMP x [mm]",
                                          "return [s]", "false triggers", "fell"],
                              "rows": rows}},
                   {"text": "Eq. (3) divides the force rise by mu g: the estimate's error "
                            "follows 1/factor − 1. The friction offset of the ZMP reference "
                            "is mu·m̂, the push the observer saw, whatever the factor; the "
                            "load's inertia in the controller's model scales with m̂. The "
                            "ZMP figures are the true centre of pressure's."}],
    }


def routes_section(out: dict, drake: str) -> dict:
    """``routes`` from ``bench_routes.py``'s output."""
    rows = []
    for name, r in out["scenarios"].items():
        velocity = not r["waypoints"]
        rows.append([f"`{name}`", r["plant"], r["sensors"], r["mass_source"],
                     "yes" if r["fell"] else "no",
                     "–" if velocity else "yes" if r["route_completed"] else "no",
                     "velocity" if velocity else str(len(r["waypoints"])),
                     _mm(r["goal_position_error_max_m"]),
                     _num(r["goal_heading_error_max_deg"]),
                     _mm(r["cart_goal_position_error_m"]),
                     _num(r["cart_goal_heading_error_deg"]),
                     _mm(r["cart_path_error_max_m"]), _num(r["torso_tilt_max_deg"]),
                     _num(r["route_time_s"], "{:.1f}"), _num(r["mass_estimate_kg"]),
                     str(r["false_triggers"]), _num(r["realtime_factor"])])
    events = []
    for name, r in out["scenarios"].items():
        for i, e in enumerate(r.get("events") or []):
            m, est = e["mass_kg"], e["estimate_kg"]
            err = ("–" if est is None else f"{est - m:+.2f} kg" if m == 0
                   else _pct(est / m - 1.0))
            events.append([f"`{name}`" if i == 0 else "", f"{e['time_s']:g} s", f"{m:g}",
                           _num(e["first_estimate_kg"]), _num(est, "{:.3f}"),
                           err.replace("-", "−"), _num(e["detection_time_s"]),
                           _num(e["return_time_s"]), _mm(e["deviation_p95_m"]),
                           str(r["false_triggers"]) if i == 0 else ""])
    s = out["summary"]
    falls = ", ".join(f"`{n}` at {r['fall_time_s']:.2f} s" for n, r in out["scenarios"].items()
                      if r["fell"]) or "none"
    text = ("\"goal worst\" = the largest error over the route's goals of the cart frame C "
            "at the time the plan reaches each goal (–: the run ended before); \"completed\" "
            "= every goal reached in order, C within 5 cm and 3° of it at one sample; "
            "\"end\" = C against the last goal at the end of the run; \"path max\" = C's "
            "largest distance from its planned path; \"time\" = when the last goal was "
            "reached; \"mass est.\" and \"false\" = the change detector's estimate at the "
            "end and its false triggers (the cart empty but in the two load runs); \"RTF\" = "
            f"two runs at a time on the 2-core machine, shared with other jobs. Falls: {falls}. "
            "Every run upright: "
            f"{'yes' if s['all_upright'] else 'no'}; every route completed: "
            f"{'yes' if s['all_completed'] else 'no'}; every goal within 5 cm and 3°: "
            f"{'yes' if s['all_goals_within_5cm_3deg'] else 'no'}.")
    return {
        "title": "Routes (`benchmarks/bench_routes.py`)",
        "order": 15, "measured": _measured(drake),
        "recorded": "benchmarks/bench_routes.py (make bench)",
        "conditions": {"sensors": REALISTIC_SENSORS,
                       "mass_source": "estimated (the change detector; the cart empty but "
                                      "in `route_square_load` and `route_velocity`)",
                       "plant": "per row: ideal (the controller's own model, the cart on "
                                "swivel casters) or realistic (`plant: {preset: realistic}`, "
                                "casters on, as in the robustness study)",
                       "configuration": DEFAULT_CONFIGURATION,
                       "seeds": "each scenario's own random_seed (0)"},
        "blocks": [{"table": {"columns": ["route", "plant", "sensors", "mass", "fell",
                                          "completed", "goals", "goal worst [mm]",
                                          "goal worst [°]", "end [mm]", "end [°]",
                                          "path max [mm]", "tilt max [°]", "time [s]",
                                          "mass est. [kg]", "false", "RTF"], "rows": rows}},
                   {"text": text}] + _route_events_blocks(events),
    }


def _route_events_blocks(events: list) -> list:
    """The loads-on-routes table and its note (none without events)."""
    if not events:
        return []
    return [{"table": {"columns": ["route", "event", "load [kg]", "first est. [kg]",
                                   "estimate [kg]", "error", "detected [s]", "return [s]",
                                   "p95 dev. [mm]", "false"], "rows": events}},
            {"text": "The loads on routes: \"first est.\" = the first estimate published "
                     "after the event, \"estimate\" = the last before the next event (or the "
                     "end); \"return\" = from the event until the mean local ZMP x of every "
                     "whole step stays within 3 mm of the no-load value (–: never); \"p95 "
                     "dev.\" = the 95th percentile of the local ZMP's distance from that value "
                     "after the event; \"false\" = the run's false triggers."}]


#: The speed rows (``keys_table``) :func:`add_speed_rows` puts after the row
#: holding each of these keys.
_REPLAY_AFTER = "closed_loop_over_plant_only"
_PYTHON_AFTER = "closed_loop_over_plant_only_without_python"


def speed_rows(speed: dict) -> tuple[list[dict], list[dict]]:
    """The ``keys_table`` rows of ``bench_speed.py``'s walking replay and of
    its Python time per tick (the systems by decreasing time, six a row), from
    its output ``speed``: ``(replay rows, Python rows)``."""
    replay = [
        {"label": "`walking_replay_realtime_factor` (the same physics, fed the walk's "
                  "logged desired states by C++ sources)",
         "keys": ["walking_replay_realtime_factor"], "format": "{:.2f}", "note": ""},
        {"label": "`closed_loop_over_walking_replay`",
         "keys": ["closed_loop_over_walking_replay"], "format": "**{:.2f}**",
         "note": "the closed loop against the physics of the walk it simulates"},
        {"label": "`walking_replay_state_error` (the final `[q; v]`, replay against "
                  "closed loop)", "keys": ["walking_replay_state_error"],
         "format": "{:.1e}", "note": "max abs difference: the replay is the same physics"},
    ]
    systems = sorted((k for k in speed if k.startswith("tick_python_us_")
                      and k != "tick_python_us_total"), key=lambda k: -speed[k])
    python = [
        {"label": "`tick_python_us_total` (the Python callbacks per 10 ms tick, timed in "
                  "the loop)", "keys": ["tick_python_us_total"], "format": "{:.0f} µs",
         "note": ""},
        {"label": "`tick_python_calls` / `tick_python_overhead_us`",
         "keys": ["tick_python_calls", "tick_python_overhead_us"], "format": "{:.0f}",
         "note": "callbacks per tick / µs the timers add to a tick"},
    ]
    for i in range(0, len(systems), 6):
        keys = systems[i:i + 6]
        python.append({
            "label": " / ".join([f"`{keys[0]}`"]
                                + [f"`{k[len('tick_python_us_'):]}`" for k in keys[1:]]),
            "keys": keys, "format": "{:.0f} µs", "note": ""})
    return replay, python


def add_speed_rows(section: dict, speed: dict) -> None:
    """Puts :func:`speed_rows` into the speed ``section``'s keys table, the
    replay rows after ``closed_loop_over_plant_only`` and the Python rows after
    ``closed_loop_over_plant_only_without_python`` (at the end when that row
    is missing), replacing the rows of an earlier run."""
    table = next((b["keys_table"] for b in section.get("blocks", []) if "keys_table" in b),
                 None)
    if table is None:
        return
    replay, python = speed_rows(speed)
    ours = {"walking_replay_realtime_factor", "closed_loop_over_walking_replay",
            "walking_replay_state_error", "tick_python_calls", "tick_python_overhead_us"}
    table[:] = [r for r in table if not any(k in ours or k.startswith("tick_python_us_")
                                            for k in r["keys"])]
    for rows, after in ((replay, _REPLAY_AFTER), (python, _PYTHON_AFTER)):
        at = next((i + 1 for i, r in enumerate(table) if after in r["keys"]), len(table))
        table[at:at] = rows


def _mm(x) -> str:
    """A length [m] in millimetres, one decimal ("–" for none)."""
    return _num(None if x is None else 1e3 * x, "{:.1f}")


def trim_section(out: dict, drake: str) -> dict:
    """``zmp_trim`` from ``bench_trim.py``'s output (the trim on and off, tuning seeds)."""
    runs = {(r["seed"], r["trim"]): r for r in out["runs"]}
    rows = []
    for seed in dict.fromkeys(r["seed"] for r in out["runs"]):
        on, off = runs[(seed, True)], runs[(seed, False)]
        trims = on.get("trim_final_m") or [None, None]
        rows.append([f"{on['load_kg']:g} kg", str(seed), str(on["floor"]),
                     _num(on["load_phase"]),
                     _inf("inf" if off["return_time_s"] is None else off["return_time_s"]),
                     _inf("inf" if on["return_time_s"] is None else on["return_time_s"]),
                     _mm(off["last_six_steps_error_max_m"]),
                     _mm(on["last_six_steps_error_max_m"]),
                     " / ".join(_mm(v) for v in trims),
                     f"{_num(off['mass_estimate_kg'])} / {_num(on['mass_estimate_kg'])}",
                     f"{off['false_triggers']} / {on['false_triggers']}",
                     f"{'yes' if off['fell'] else 'no'} / {'yes' if on['fell'] else 'no'}"])
    return {
        "title": "The measured-ZMP trim, on and off (`benchmarks/bench_trim.py`)",
        "order": 41, "measured": _measured(drake),
        "recorded": "benchmarks/bench_trim.py (make bench)",
        "conditions": {"sensors": HELD_OUT_SENSORS,
                       "mass_source": "estimated (the change detector triggers the "
                                      "compensation); the load at the seed's time in the "
                                      "gait cycle from 7.65 s",
                       "plant": "the robustness study's realistic plant on its unknown floors "
                                "(floor k: `plant.floor_seed` 7000 + k), the robot's mu from "
                                "that floor's identification",
                       "configuration": DEFAULT_CONFIGURATION + ", on (`trim.enabled`, the "
                                        "default) and off; 2 cm steps, as the robustness study",
                       "seeds": "tuning seeds 1002, 1102, 1103, 1106, 1108, 1202 (the old "
                                "robustness range): the trim's settings (gain 0.5, one "
                                "settling step, 10 mm clamp) were chosen on these runs, so "
                                "they are not held-out figures"},
        "blocks": [{"table": {"columns": ["load", "seed", "floor", "load phase",
                                          "return [s] off", "on",
                                          "6 steps before the stop, largest error [mm] off", "on",
                                          "trim at the end L / R [mm]",
                                          "estimate [kg] off / on",
                                          "false triggers off / on", "fell off / on"],
                              "rows": rows}},
                   {"text": "The return is the time from the load until the true CoP's local "
                            "deviation, in whole-step means, stays within 3 mm of its "
                            "no-load value to the end (∞: never); the error column is the "
                            "largest of the six whole steps' means before the stop against "
                            "that value. "
                            "Without the trim the runs that never return keep one support "
                            "foot's steps 4–7 mm off: the true push differs from one foot's "
                            "steps to the other's (by about 1 N with 5 kg on floor 2), which "
                            "the robot's rolling law, one mass and one mu, cannot hold. The trim "
                            "does not leave the estimate alone: on floors 2 and 3 the final "
                            "estimate is 4–7 % higher with it (the observer reads part of "
                            "the lean that alternates from foot to foot as push)."}],
    }


def publish_confirmed_section(out: dict, drake: str) -> dict:
    """``publish_confirmed`` from ``bench_publish_confirmed.py``'s output (the
    events set with ``estimator.publish_confirmed`` off and on)."""
    runs = {(r["name"], r["publish_confirmed"]): r for r in out["runs"]}
    rows = []
    for name in dict.fromkeys(r["name"] for r in out["runs"]):
        off, on = runs[(name, False)], runs[(name, True)]
        for i, (a, b) in enumerate(zip(off["events"], on["events"], strict=True)):
            def first(e):
                err = e.get("first_estimate_error_rel")
                return (f"{_num(e['first_estimate_kg'])} ({_pct(err)})" if err is not None
                        else _num(e["first_estimate_kg"]))
            rows.append([f"`{name}`" if i == 0 else "", f"{a['time_s']:g} s", f"{a['mass_kg']:g}",
                         first(a), first(b), _num(a["first_estimate_time_s"]),
                         _num(b["first_estimate_time_s"]),
                         _inf("inf" if a["return_time_s"] is None else a["return_time_s"]),
                         _inf("inf" if b["return_time_s"] is None else b["return_time_s"]),
                         (f"{'yes' if off['fell'] else 'no'} / {'yes' if on['fell'] else 'no'}"
                          if i == 0 else "")])
    s = out["summary"]

    def line(k, label):
        x = s[k]
        return (f"{label}: the first estimate within 20 % of the change in "
                f"{x['first_estimate_within_20pct']} of {x['load_changes']} load changes, "
                f"the return median {_inf(x['return_time_s_median'])} s over "
                f"{x['events']} events ({x['never_back']} never back), falls: "
                f"{', '.join(x['falls']) or 'none'}, false triggers {x['false_triggers']}")
    return {
        "title": "A change published by the step after it (`estimator.publish_confirmed`, "
                 "`benchmarks/bench_publish_confirmed.py`)",
        "order": 31, "measured": _measured(drake),
        "recorded": "benchmarks/bench_publish_confirmed.py (make bench)",
        "conditions": {"sensors": REALISTIC_SENSORS,
                       "mass_source": "estimated (the change detector)",
                       "plant": "the controller's own model (no `plant:` realism)",
                       "configuration": DEFAULT_CONFIGURATION + "; `estimator."
                                        "publish_confirmed` off (the default) and on",
                       "seeds": "each scenario's own random_seed (the events set)"},
        "blocks": [{"table": {"columns": ["scenario", "event", "load [kg]",
                                          "first estimate [kg] off", "on",
                                          "published at [s] off", "on", "return [s] off",
                                          "on", "fell off / on"], "rows": rows}},
                   {"text": line("off", "Off (the default)") + "; " + line("on", "on") + "."},
                   {"text": "The step that holds a change holds it only for the part of the "
                            "step the load was on (a load put on mid-step), so the estimate "
                            "it publishes is that part of the load; published by the next "
                            "step, the first estimate is a whole step's. But the scheduler "
                            "then starts the compensation one step (0.75 s) later, and "
                            "every return is that much later. It stays off by default: the "
                            "earlier, partial compensation is what keeps the carpet's 4 kg "
                            "from a fall."}],
    }


def pair_test_section(out: dict, drake: str) -> dict:
    """``change_pair_test`` from ``bench_pair_test.py``'s output (tuning seeds
    1100–1109 with the pair test and the provisional steps on and off)."""
    runs = {(r["load_kg"], r["at_boundary"], r["seed"], r["setting"]): r for r in out["runs"]}
    rows = []
    for load, boundary, seed in dict.fromkeys((r["load_kg"], r["at_boundary"], r["seed"])
                                              for r in out["runs"]):
        on, off = runs[(load, boundary, seed, "on")], runs[(load, boundary, seed, "off")]

        def est(r):
            return (f"{_num(r['estimate_kg'])} ({_pct(r['mass_error_rel'])})"
                    if r["estimate_kg"] else "missed")
        rows.append([f"{load:g}", "7.65 (a step boundary)" if boundary else
                     f"{on['load_time_s']:.2f}", str(seed), str(on["floor"]), est(on), est(off),
                     _inf("inf" if on["return_time_s"] is None else on["return_time_s"]),
                     _inf("inf" if off["return_time_s"] is None else off["return_time_s"]),
                     f"{on['false_triggers']} / {off['false_triggers']}"])
    s = out["summary"]

    def line(k, label):
        x = s[k]
        def size(v):  # an unsigned error, "inf" for a missed load
            return "∞" if v in ("inf", float("inf")) else _num(None if v is None else 100 * v,
                                                               "{:.1f} %")
        return (f"{label}: {x['missed']} of {x['runs']} loads missed, final-estimate error "
                f"median {size(x['mass_error_rel_median'])} and worst "
                f"{size(x['mass_error_rel_worst'])}, {x['false_triggers']} false triggers, "
                f"{x['never_returned']} never back within 3 mm, {x['falls']} falls")
    return {
        "title": "The change detector's pair test and provisional steps, tuning seeds "
                 "(`benchmarks/bench_pair_test.py`)",
        "order": 32, "measured": _measured(drake),
        "recorded": "benchmarks/bench_pair_test.py (make bench)",
        "conditions": {"sensors": REALISTIC_SENSORS + " with the realistic plant's FSR and IMU "
                                                      "terms",
                       "mass_source": "estimated (the change detector)",
                       "plant": "realistic, the robustness study's unknown floors (floor = seed "
                                "mod 10), the robot's mu the floor's refined identification",
                       "configuration": DEFAULT_CONFIGURATION + " (on); `estimator."
                                        "change_pair_sigma_factor` 0, `provisional_steps` 1 "
                                        "and `blend_step_provisional` false (off: the detector "
                                        "before them)",
                       "seeds": "tuning seeds 1100–1109 (the settings were chosen on these runs: "
                                "not held-out figures)"},
        "blocks": [{"table": {"columns": ["load [kg]", "put on at [s]", "seed", "floor",
                                          "final estimate [kg] on", "off", "return [s] on",
                                          "off", "false triggers on / off"], "rows": rows}},
                   {"text": line("on", "On (the default)") + "; " + line("off", "off") + "."}],
    }


def _off_on_tables(out: dict) -> list[dict]:
    """The summary table (per load and setting) and the case table (per load
    and seed, off against on) of a tuning-seed benchmark of a setting off and
    on (``bench_fsr_saturation.py``, ``bench_mass_calibration.py``)."""
    runs = {(r["load_kg"], r["seed"], r["setting"]): r for r in out["runs"]}

    def est(r, key="estimate_kg", rel="mass_error_rel"):
        return f"{_num(r[key])} ({_pct(r[rel])})" if r[key] else "none"

    def ret(r):
        return _inf("inf" if r["return_time_s"] is None else r["return_time_s"])

    rows = []
    for load, seed in dict.fromkeys((r["load_kg"], r["seed"]) for r in out["runs"]):
        off, on = runs[(load, seed, "off")], runs[(load, seed, "on")]
        rows.append([f"{load:g}", f"{off['load_time_s']:.2f}", str(seed), str(off["floor"]),
                     est(off), est(on),
                     est(off, "first_estimate_kg", "first_estimate_error_rel"),
                     est(on, "first_estimate_kg", "first_estimate_error_rel"),
                     ret(off), ret(on), f"{off['false_triggers']} / {on['false_triggers']}"])
    summary_rows = []
    for key, x in out["summary"].items():
        setting, load = key.split("_", 1)
        summary_rows.append([
            load.replace("kg", " kg"), "on" if setting == "on" else "off",
            _inf(x["mass_error_rel_median"], "{:.1f} %", 100.0),
            _inf(x["mass_error_rel_worst"], "{:.1f} %", 100.0),
            f"{x['first_within_20pct']} of {x['runs']}", _inf(x["return_median_s"]),
            str(x["never_returned"]), str(x["false_trigger_runs"]), str(x["falls"]),
            str(x["failures"])])
    summary_rows.sort(key=lambda r: (r[0], r[1] != "off"))
    return [{"table": {"columns": ["load", "setting", "final-estimate error median",
                                   "worst", "first estimate within 20 %", "return median [s]",
                                   "never back", "false-trigger runs", "falls", "failures"],
                       "rows": summary_rows}},
            {"table": {"columns": ["load [kg]", "put on at [s]", "seed", "floor",
                                   "final estimate [kg] off", "on", "first estimate [kg] off",
                                   "on", "return [s] off", "on", "false triggers off / on"],
                       "rows": rows}}]


def _off_on_section(out: dict, drake: str, title: str, order: int, bench: str, plant: str,
                    configuration: str) -> dict:
    """The RESULTS section of a tuning-seed benchmark ``bench`` of a setting
    off and on: its tables (:func:`_off_on_tables`) under ``title``, the
    robot's mu ``plant`` and the ``configuration`` (after the default's)."""
    return {
        "title": f"{title}, tuning seeds (`benchmarks/{bench}`)",
        "order": order, "measured": _measured(drake),
        "recorded": f"benchmarks/{bench} (make bench)",
        "conditions": {"sensors": HELD_OUT_SENSORS + ", the FSRs' 25 N range",
                       "mass_source": "estimated (the change detector)",
                       "plant": "realistic, the robustness study's unknown floors (floor = seed "
                                "mod 10), the robot's mu " + plant,
                       "configuration": DEFAULT_CONFIGURATION + configuration,
                       "seeds": "tuning seeds 1100–1109, 2 and 5 kg at the seed's phase of the "
                                "gait cycle (not held-out figures)"},
        "blocks": _off_on_tables(out),
    }


def fsr_saturation_section(out: dict, drake: str) -> dict:
    """``fsr_saturation`` from ``bench_fsr_saturation.py``'s output (tuning
    seeds 1100–1109 with ``sensors.fsr_saturation`` off and on)."""
    return _off_on_section(
        out, drake, "FSR saturation: the readings completed from the weight balance", 33,
        "bench_fsr_saturation.py", "the floor's refined identification made with the same setting",
        " without the mass calibration (off); with `sensors.fsr_saturation: true` (on)")


def mass_calibration_section(out: dict, drake: str) -> dict:
    """``mass_calibration`` from ``bench_mass_calibration.py``'s output
    (tuning seeds 1100–1109 with ``estimator.mass_calibration`` empty and the
    floor's pairs)."""
    return _off_on_section(
        out, drake, "The robot's two-point mass calibration", 34, "bench_mass_calibration.py",
        "the floor's refined identification",
        "; `estimator.mass_calibration` empty (off) or the floor's pairs (on, as in the "
        "held-out studies; the setting was chosen on these runs)")
