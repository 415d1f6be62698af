"""Comparison reports: suites of runs declared as TOML, run anywhere, reported from their saved layouts.

A *suite* (:mod:`comparison.suite`) lists runs: a method of
:data:`comparison.methods.METHODS`, its inputs, seeds, parameters and the
paper's published figure with its source. :mod:`comparison.execute` runs
every (run, seed) job in this process, in local processes or on a Dask
cluster, and keeps each finished job in a cache keyed by a hash of its
configuration and the package version (:mod:`comparison.store`).
:mod:`comparison.figures` recomputes every number from the saved layouts
after checking each of them, and :mod:`comparison.report` and
:mod:`comparison.plots` write the report; :mod:`comparison.browser` checks it
opens offline in headless Chromium. ``mosaicist compare`` is the command
(:mod:`cli.compare`).
"""
