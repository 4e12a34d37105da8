"""optimize: design searches and parameter fits on top of the jaxwheel model.

Pure objectives ``(soil, wheel, load) -> scalar`` and optax loops on exact (implicit)
gradients: the wheel pressure (or design) that maximises tractive efficiency, and soil
parameters identified from single-wheel test data, and the rover-level figures (operating
slip, energy per metre, steepest slope).
"""

if __name__ != "jaxwheel.optimize":  # imported by its folder name from a checkout's root
    raise ImportError(
        "the optimize/ folder is installed as the package jaxwheel.optimize: "
        "use `from jaxwheel import optimize` (or `from jaxwheel.optimize import ...`)"
    )


from ._constraints import CONSTRAINTS as CONSTRAINTS
from ._data import QUANTITIES as QUANTITIES
from ._data import SLIP_ANGLE_TOLERANCE_DEG as SLIP_ANGLE_TOLERANCE_DEG
from ._data import SlipAngleClampedWarning as SlipAngleClampedWarning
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
from ._fit3d import BOUNDS_3D as BOUNDS_3D
from ._fit3d import DEFAULT_PARAMS_3D as DEFAULT_PARAMS_3D
from ._fit3d import DEFAULT_PARAMS_RFT as DEFAULT_PARAMS_RFT
from ._fit3d import RECOMMENDED_OPTIONS_3D as RECOMMENDED_OPTIONS_3D
from ._fit3d import RECOMMENDED_OPTIONS_RFT as RECOMMENDED_OPTIONS_RFT
from ._fit3d import START_3D as START_3D
from ._fit3d import Fit3DResult as Fit3DResult
from ._fit3d import default_optimizer_3d as default_optimizer_3d
from ._fit3d import fit_3d as fit_3d
from ._fit3d import rft_soil as rft_soil
from ._fit3d import start_soil_3d as start_soil_3d
from ._fit_record import FIT_SCHEMA as FIT_SCHEMA
from ._fit_record import FittedModel as FittedModel
from ._fit_record import fitted_model as fitted_model
from ._fit_record import read_fit as read_fit
from ._grid import objective_grid as objective_grid
from ._objectives import EnergyAtDrawbar as EnergyAtDrawbar
from ._objectives import EtaAtDrawbar as EtaAtDrawbar
from ._objectives import EtaAtSlip as EtaAtSlip
from ._objectives import MeanEtaOverBand as MeanEtaOverBand
from ._objectives import ObjectiveEval as ObjectiveEval
from ._objectives import energy_per_metre as energy_per_metre
from ._objectives import eta_at_drawbar as eta_at_drawbar
from ._objectives import eta_at_slip as eta_at_slip
from ._objectives import mean_eta_over_band as mean_eta_over_band
from ._predict import PREDICT_SCHEMA as PREDICT_SCHEMA
from ._predict import Prediction as Prediction
from ._predict import predict as predict
from ._result import OptimumResult as OptimumResult
from ._rover import Rover as Rover
from ._rover import operating_point as operating_point
from ._rover import rover_figures as rover_figures
from ._rover import steepest_slope as steepest_slope
from ._search1d import objective_curve as objective_curve
from ._search1d import optimal_pressure as optimal_pressure
from ._step import default_optimizer as default_optimizer
from ._step import sign_step as sign_step
from ._synthetic import synthetic_data as synthetic_data
from ._wheel_groups import split_by_wheel as split_by_wheel
from ._wheel_json import wheel_from_json as wheel_from_json
from ._wheel_json import wheel_to_json as wheel_to_json
