"""The ``dompi`` command-line interface."""
