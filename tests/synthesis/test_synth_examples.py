"""The Examples sections of the disturbance modules run and print what they show."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = ["synthesis.shaping", "synthesis.sampling", "synthesis.anisotropy_estimate",
           "synthesis.attenuation"]


@pytest.mark.parametrize("name", MODULES)
def test_examples(name: str) -> None:
    module = importlib.import_module(name)
    failures, tried = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert tried > 0 and failures == 0
