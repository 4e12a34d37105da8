"""The seed paper's simulation study (Sec 4, Table 2), one concept per module.

- :mod:`.study`: the Table 2 cases, the slip grid and :func:`~.study.run_study` (the
  library calls), giving a :class:`~.study.PaperStudy`;
- :mod:`.notes`: why a number is missing or flagged, in words;
- :mod:`.tables`: the static table (rows and fixed-width text);
- :mod:`.export`: ``static.csv``, ``sweep.csv`` and the ``jaxwheel-sweep/1`` JSON;
- :mod:`.checks` and :mod:`.claims`: the Sec 4.2 claims, judged by code;
- :mod:`.report`: ``paper_report.md``;
- :mod:`.plots`: Figs 3–8 (matplotlib, imported only from there).

``jaxwheel paper`` (:mod:`jaxwheel.cli.paper`) runs them in that order.
"""

from .claims import CLAIMS as CLAIMS
from .claims import judge as judge
from .study import PaperStudy as PaperStudy
from .study import WheelCase as WheelCase
from .study import run_study as run_study
