"""Evaluation of a run from its logged signals: the public ``metrics.json``
metrics (:mod:`~cartpush_drake.evaluation.metrics`: ZMP windows, support
margin, mass estimate) and the run's events
(:mod:`~cartpush_drake.evaluation.events`: sensor faults found, a stalled
cart)."""
