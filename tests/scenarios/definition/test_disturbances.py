"""Noise is drawn up front from the seed: same seed, same noise; amplified in its windows."""

from __future__ import annotations

import numpy as np

from scenarios.definition.disturbances import NoiseSettings, draw_noise


def test_noise_is_seeded_and_amplified_in_windows():
    settings = NoiseSettings(measurement_std=5e-5, process_std=0.01)
    t = np.arange(901) * 0.01
    a, b, c = draw_noise(settings, t, 7), draw_noise(settings, t, 7), draw_noise(settings, t, 8)
    assert np.array_equal(a.measurement, b.measurement) and np.array_equal(a.process, b.process)
    assert not np.allclose(a.measurement, c.measurement)
    inside = (t >= 2.2 - 1e-9) & (t < 3.2 - 1e-9) | (t >= 4.2 - 1e-9) & (t < 5.2 - 1e-9) \
        | (t >= 6.2 - 1e-9) & (t < 7.2 - 1e-9)
    assert inside.sum() == 300
    assert np.array_equal(a.level, np.where(inside, 10.0, 1.0))
    # sample std inside vs outside: ten times, within sampling error of 1800 / 3600 draws
    ratio = a.measurement[inside].std() / a.measurement[~inside].std()
    assert 9.0 < ratio < 11.0
    assert abs(a.measurement[~inside].std() / 5e-5 - 1.0) < 0.05
    assert abs(a.process[~inside].std() / 0.01 - 1.0) < 0.07


def test_zero_noise_is_exactly_zero():
    samples = draw_noise(NoiseSettings(measurement_std=0.0), np.arange(10) * 0.01, 0)
    assert not samples.measurement.any() and not samples.process.any()
