"""optimize: design searches and parameter fits on top of the jaxwheel model.

Pure objectives ``(soil, wheel, load) -> scalar`` and optax loops on exact (implicit)
gradients: the wheel pressure (or design) that maximises tractive efficiency, and soil
parameters identified from single-wheel test data.
"""

if __name__ != "jaxwheel.optimize":  # imported by its folder name from a checkout's root
    raise ImportError(
        "the optimize/ folder is installed as the package jaxwheel.optimize: "
        "use `from jaxwheel import optimize` (or `from jaxwheel.optimize import ...`)"
    )


from ._constraints import CONSTRAINTS as CONSTRAINTS
from ._data import QUANTITIES as QUANTITIES
from ._data import WheelData as WheelData
from ._data import read_csv as read_csv
from ._data import write_csv as write_csv
from ._design import optimal_design as optimal_design
from ._fit import DEFAULT_PARAMS as DEFAULT_PARAMS
from ._fit import PARAM_NAMES as PARAM_NAMES
from ._fit import FitOptions as FitOptions
from ._fit import FitResult as FitResult
from ._fit import IdentifiabilityWarning as IdentifiabilityWarning
from ._fit import fit_soil as fit_soil
from ._objectives import EtaAtDrawbar as EtaAtDrawbar
from ._objectives import EtaAtSlip as EtaAtSlip
from ._objectives import MeanEtaOverBand as MeanEtaOverBand
from ._objectives import ObjectiveEval as ObjectiveEval
from ._objectives import eta_at_drawbar as eta_at_drawbar
from ._objectives import eta_at_slip as eta_at_slip
from ._objectives import mean_eta_over_band as mean_eta_over_band
from ._predict import Prediction as Prediction
from ._predict import predict as predict
from ._result import OptimumResult as OptimumResult
from ._search1d import objective_curve as objective_curve
from ._search1d import optimal_pressure as optimal_pressure
from ._step import default_optimizer as default_optimizer
from ._step import sign_step as sign_step
from ._synthetic import synthetic_data as synthetic_data
