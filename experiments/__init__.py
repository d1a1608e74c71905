"""Orchestration and reporting: matches, benchmarks and the ``ssl-soccer`` command line."""
