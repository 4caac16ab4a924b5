"""Figure and value builders; each module registers itself in :mod:`reports.registry`."""
