"""The estimation studies, one module each: ``cartpush-drake study NAME --out DIR [--quick]``.

* ``mass-accuracy`` (:mod:`~cartpush_drake.studies.mass_accuracy`): the load
  estimate against the truth, 0–8 kg, flat and carpet, several observer designs;
* ``identify-mu`` (:mod:`~cartpush_drake.studies.identify_mu`): the paper's
  Fig. 3, mu by least squares;
* ``slope`` (:mod:`~cartpush_drake.studies.slope`): the paper's Fig. 2, the
  push on flat ground and on a ramp;
* ``robustness`` (:mod:`~cartpush_drake.studies.robustness`): the Fig. 8
  protocol held out: reporting seeds, randomised plants (realistic sensors,
  plant realism on), the load at any phase, an unknown floor whose mu the
  robot identified;
* ``events`` (:mod:`~cartpush_drake.studies.events`): loads that come and go
  (the kinds of ``diagrams/events/``) with random times, phases and masses on
  reporting seeds;
* ``push-recovery`` (:mod:`~cartpush_drake.studies.push_recovery`): the
  largest shove on the torso the pushing walk survives, by bisection.

``quick=True`` runs a short version (two loads, 2-step windows, shorter walks)
for the tests. Outputs are written to a temporary folder and moved into DIR.
:mod:`~cartpush_drake.studies.show_models` is the ``show-models`` run.
"""

from __future__ import annotations

import math
from pathlib import Path

from cartpush_drake.studies import (
    events,
    identify_mu,
    mass_accuracy,
    push_recovery,
    robustness,
    slope,
)
from cartpush_drake.studies.common import write_study

#: The studies :func:`run_study` knows: each module has ``run(quick)``,
#: ``plot(out, extra, folder)`` and ``JSON_NAME``.
_STUDIES = {"mass-accuracy": mass_accuracy, "identify-mu": identify_mu, "slope": slope,
            "robustness": robustness, "events": events, "push-recovery": push_recovery}
#: The studies that take ``seeds`` (robustness: per load; events: runs).
SEEDED_STUDIES = ("robustness", "events")
STUDY_NAMES = tuple(_STUDIES)


def run_study(name: str, out_dir, quick: bool = False, seeds: int | None = None) -> int:
    """Runs a study and writes its JSON and plots into ``out_dir``; returns 0.

    Raises:
        ValueError: an unknown study name (the CLI turns it into exit status 2).
    """
    if name not in _STUDIES:
        raise ValueError(f"unknown study {name!r}; one of {', '.join(STUDY_NAMES)}")
    study = _STUDIES[name]
    out, extra = study.run(quick, seeds=seeds) if seeds is not None else study.run(quick)
    written = write_study(out, extra, study.plot, study.JSON_NAME, Path(out_dir))
    print(f"study {name}{' (quick)' if quick else ''}: {_headline(out)}")
    for p in written:
        print(f"  {p}")
    return 0


def _headline(out: dict) -> str:
    """One line with the study's main figures and whether its targets are met."""
    def pct(x):
        return "n/a" if x is None else f"{100 * x:.1f} %"

    if out["study"] == "mass-accuracy":
        s = out["summary"]
        return (f"flat 2-8 kg max |error| {pct(s['flat_default_max_abs_relative_error'])} "
                f"(target met: {s['flat_default_all_within_target']}), ±10 % gains "
                f"{pct(s['flat_gain10_max_abs_relative_error'])} "
                f"({s['flat_gain10_all_within_target']}), Kalman t90 max "
                f"{s['kalman_t90_s_max'] or math.nan:.2f} s ({s['kalman_t90_within_target']}); "
                f"falls: {', '.join(s['falls']) or 'none'}")
    if out["study"] == "robustness":
        return robustness.headline(out)
    if out["study"] == "events":
        return events.headline(out)
    if out["study"] == "push-recovery":
        return push_recovery.headline(out)
    if out["study"] == "identify-mu":
        return "; ".join(f"{fl} mu {e.get('mu_fit', math.nan):.4f} ± "
                         f"{e.get('mu_standard_error', math.nan):.4f} (true {e['mu_true']:g})"
                         for fl, e in out["floors"].items()) + \
            f"; target met: {out['all_within_target']}"
    return "; ".join(f"{c['label']}: measured {c.get('force_measured_N', math.nan):.2f} N, "
                     f"predicted {c.get('force_predicted_N', math.nan):.2f} N"
                     for c in out["cases"]) + f"; target met: {out['all_within_target']}"
