"""The ``moving-slide`` command line (:func:`scenarios.cli.main.main`) and its commands."""
