"""Reporting a run: its output folder and valid JSON
(:mod:`~cartpush_drake.reporting.outputs`), the Meshcat recording
(:mod:`~cartpush_drake.reporting.recording`) and the figures
(:mod:`~cartpush_drake.reporting.plotting`)."""
