"""Applications built on the public ``jaxwheel`` API, as a user's code would be.

- :mod:`jaxwheel.apps.paper`: the seed paper's simulation study (Sec 4, Table 2): the
  cases and sweep, the CSV/JSON files, the figures and the report on its claims.
- :mod:`jaxwheel.apps.fit_summary`: the text report and the figure of a soil fit
  (:class:`optimize.FitResult`).
- :mod:`jaxwheel.apps.pressure_summary`: the figure of a wheel-pressure search
  (:class:`optimize.OptimumResult`).

The core never imports this package, and importing it imports nothing: each module is
imported where it is used (the figures pull matplotlib, the summaries read optimize's
results).
"""
