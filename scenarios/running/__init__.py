"""Experiments: one run simulated, measured and recorded; a comparison of controllers.
Composes every layer below it; only :mod:`scenarios.cli` sits above."""
