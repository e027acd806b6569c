"""What a run leaves behind: the Rerun recording, the report (table, JSON), the figure.
Builds on :mod:`scenarios.evaluation` and the layers below it."""
