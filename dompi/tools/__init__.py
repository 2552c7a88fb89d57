"""Command-line tools over the bus (``dompi echo``, ``hz``, ``goal``, ``stats``)."""
