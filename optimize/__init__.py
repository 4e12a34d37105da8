"""optimize: design searches and parameter fits on top of the jaxwheel model.

Pure objectives ``(soil, wheel, load) -> scalar`` and optax loops on exact (implicit)
gradients: the wheel pressure (or design) that maximises tractive efficiency, and soil
parameters identified from single-wheel test data.
"""

from ._constraints import CONSTRAINTS as CONSTRAINTS
from ._data import QUANTITIES as QUANTITIES
from ._data import WheelData as WheelData
from ._data import read_csv as read_csv
from ._data import write_csv as write_csv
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
from ._pressure import OptimumResult as OptimumResult
from ._pressure import objective_curve as objective_curve
from ._pressure import optimal_design as optimal_design
from ._pressure import optimal_pressure as optimal_pressure
from ._synthetic import synthetic_data as synthetic_data
