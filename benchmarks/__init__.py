"""Benchmarks of jaxwheel against the baselines a user would otherwise write.

Run them with ``python -m benchmarks.run [--quick] [--cli]`` and turn the JSON it writes
into ``benchmarks/RESULTS.md`` with ``python -m benchmarks.report`` (benchmarks/README.md
says what each section measures). The two baselines implement the same model and the same
readings of the seed paper as jaxwheel, with their own code and no import of jaxwheel:

* :mod:`benchmarks.scipy_reference`: adaptive ``scipy.integrate.quad`` per contact
  section and ``scipy.optimize.brentq`` for the sinkage, one slip point at a time;
* :mod:`benchmarks.numpy_reference`: vectorised NumPy over points with the same fixed
  Gauss–Legendre rule and the same root finders as jaxwheel (:mod:`benchmarks._np_root`,
  with dual-number derivatives from :mod:`benchmarks._dual`), the fair fast peer.

Modules: :mod:`~benchmarks.run` (the command and its sections), one per measurement
(:mod:`~benchmarks.throughput`, :mod:`~benchmarks.gradient_cost`,
:mod:`~benchmarks.compile_cost`, :mod:`~benchmarks.accuracy`,
:mod:`~benchmarks.float32_accuracy`, :mod:`~benchmarks.memory`, :mod:`~benchmarks.devices`,
:mod:`~benchmarks.cost_3d`, :mod:`~benchmarks.cli_startup`), :mod:`~benchmarks.cases`
(the batches), :mod:`~benchmarks.agree` (the agreement gate), :mod:`~benchmarks.baselines`
(running the two baselines on a batch), :mod:`~benchmarks._harness` (timers, compile
counter, conditions, child processes), :mod:`~benchmarks._worker` (the child processes'
tasks), :mod:`~benchmarks.report` and :mod:`~benchmarks._report_tables` (Markdown from the
JSON).

Timings are only ever reported as ratios measured in one process; no test asserts a
speed.
"""
