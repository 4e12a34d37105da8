"""Benchmarks of jaxwheel against the baselines a user would otherwise write.

Run them with ``python -m benchmarks.run [--quick] [--json PATH]``; results of the last
full run are in ``benchmarks/RESULTS.md``. The two baselines implement the same model
and the same readings of the seed paper as jaxwheel, with their own code and no import
of jaxwheel:

* :mod:`benchmarks.scipy_reference`: adaptive ``scipy.integrate.quad`` per contact
  section and ``scipy.optimize.brentq`` for the sinkage, one slip point at a time;
* :mod:`benchmarks.numpy_reference`: vectorised NumPy over points with the same fixed
  Gauss–Legendre rule and the same root finders as jaxwheel (:mod:`benchmarks._np_root`:
  scan + Illinois, or scan + safeguarded Newton with dual-number derivatives,
  :mod:`benchmarks._dual`), the fair fast peer.

Modules: :mod:`~benchmarks.run` (the CLI and runner), one per measurement
(:mod:`~benchmarks.throughput`, :mod:`~benchmarks.gradient_cost`,
:mod:`~benchmarks.compile_cost`, :mod:`~benchmarks.accuracy`, :mod:`~benchmarks.memory`,
:mod:`~benchmarks.devices`, :mod:`~benchmarks.cli_startup`), :mod:`~benchmarks.baselines`
(running the two baselines on a batch), :mod:`~benchmarks._harness` (timers, compile
counter, child processes), :mod:`~benchmarks.report` (Markdown from the JSON),
:mod:`~benchmarks.solver_compare` and :mod:`~benchmarks.issue11_table` (issue 11's tables).

Timings are only ever reported as ratios measured in one process; no test asserts a
speed.
"""
