"""Benchmarks (``nox -s bench``): see :mod:`sfx.bench.suite`."""
