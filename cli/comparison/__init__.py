"""Comparison reports: suites of runs declared as TOML, run anywhere, reported from their saved layouts.

A *suite* (:mod:`cli.comparison.suite`) lists runs: a method of
:data:`cli.comparison.methods.METHODS`, its inputs, seeds, parameters and the
paper's published figure with its source. :mod:`cli.comparison.execute` runs
every (run, seed) job in this process, in local processes or on a Dask
cluster, and keeps each finished job in a cache keyed by a hash of its
configuration and of the code that makes layouts (:mod:`cli.comparison.store`).
:mod:`cli.comparison.figures` recomputes every number from the saved layouts
after checking each of them, and :mod:`cli.comparison.report` and
:mod:`cli.comparison.plots` write the report. ``mosaicist compare`` is the
command (:mod:`cli.compare`), the project's one benchmark runner. (The
developer scripts ``tools/readme.py`` and ``tools/check_report_in_browser.py``
render the README's tables from the committed reports and open a report in
headless Chromium offline.)
"""
