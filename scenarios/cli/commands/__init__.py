"""Subcommands of the ``moving-slide`` CLI; each module registers one (see scenarios.cli.main)."""

from scenarios.cli.commands import attenuation, campaign, compare, model, robustness, run, synth

ALL = (model, synth, run, compare, campaign, robustness, attenuation)
