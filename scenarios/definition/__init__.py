"""What a scenario is: settings and their TOML files, the trajectory and reference, the
disturbances. Imports nothing from the other layers of :mod:`scenarios`."""
