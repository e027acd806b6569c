"""One closed-loop run against MuJoCo: controllers by name, static gains (synthesised and
cached), the stepping loop and its run log. Builds on :mod:`scenarios.definition` only."""
