"""What a run measured: metrics, and the paper's claims as metrics that can fail. Builds on
:mod:`scenarios.simulation` (the run log) and :mod:`scenarios.definition`."""
