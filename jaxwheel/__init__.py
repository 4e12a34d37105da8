"""jaxwheel: differentiable terramechanics of flexible and rigid wheels on deformable soil.

Implements the wheel–soil model of "Modeling of Flexible and Rigid Wheels for
Exploration Rover on Rough Terrain" (static deflection and sinkage, three-section
contact patch, drawbar pull, torque and tractive efficiency), read as docs/model.md
records, in JAX: jit-compiled, vmapped over slips and designs, and reverse-mode
differentiable through its solvers by implicit differentiation.

Two layers (docs/model.md, "Code map"):

* the per-lane core, plain JAX that callers ``jit``/``vmap``/``grad`` themselves:
  :func:`solve_static`, :func:`solve_dynamic` (and :func:`first_root`, the root finder
  with its implicit VJP), with :func:`validate_inputs` / :func:`prepare_inputs` for the
  eager checks and the dtype rule;
* the batched convenience layer: :func:`static_state`, :func:`performance`,
  :func:`sweep` (validated, broadcast, jitted, chunked).
"""

from ._batched import performance as performance
from ._batched import static_state as static_state
from ._batched import sweep as sweep
from ._compile import Runner as Runner
from ._compile import compiler_options as compiler_options
from ._compile import direct_call as direct_call
from ._compile import jit as jit
from ._model.bekker import bekker_modulus as bekker_modulus
from ._model.bulldozing import bulldozing_force as bulldozing_force
from ._model.dynamic import solve_dynamic as solve_dynamic
from ._model.forces import SectionForces as SectionForces
from ._model.forces import section_forces as section_forces
from ._model.grousers import shear_radius as shear_radius
from ._model.lateral import LateralForces as LateralForces
from ._model.lateral import lateral_forces as lateral_forces
from ._model.performance import Performance as Performance
from ._model.slip_sinkage import sinkage_exponent as sinkage_exponent
from ._model.static import StaticState as StaticState
from ._model.static import solve_static as solve_static
from ._model.stress import SECTION_NAMES as SECTION_NAMES
from ._model.stress import ContactGeometry as ContactGeometry
from ._model.stress import contact_geometry as contact_geometry
from ._numerics.quadrature import gauss_legendre as gauss_legendre
from ._outcomes import REASONS as REASONS
from ._outcomes import Reason as Reason
from ._outcomes import Validity as Validity
from ._outcomes import reason_codes as reason_codes
from ._params.inputs import cast_tree as cast_tree
from ._params.inputs import common_dtype as common_dtype
from ._params.inputs import prepare_inputs as prepare_inputs
from ._params.inputs import validate_inputs as validate_inputs
from ._params.load import GRAVITY as GRAVITY
from ._params.load import Load as Load
from ._params.load import gravity_value as gravity_value
from ._params.options import BRAKING_OPTIONS as BRAKING_OPTIONS
from ._params.options import DEFAULT_OPTIONS as DEFAULT_OPTIONS
from ._params.options import LATERAL_OPTIONS as LATERAL_OPTIONS
from ._params.options import TORQUE_OPTIONS as TORQUE_OPTIONS
from ._params.options import ModelOptions as ModelOptions
from ._params.presets import PAPER_PRESSURES as PAPER_PRESSURES
from ._params.presets import paper_case as paper_case
from ._params.presets import paper_soil as paper_soil
from ._params.presets import paper_wheel as paper_wheel
from ._params.ranges import PARAMETER_RANGES as PARAMETER_RANGES
from ._params.ranges import TESTED_DOMAIN as TESTED_DOMAIN
from ._params.ranges import ParameterRange as ParameterRange
from ._params.ranges import check_range as check_range
from ._params.ranges import is_concrete as is_concrete
from ._params.soil import SOIL_3D_FIELDS as SOIL_3D_FIELDS
from ._params.soil import Soil as Soil
from ._params.soil_library import SOILS as SOILS
from ._params.soil_library import SoilRecord as SoilRecord
from ._params.soil_library import soil_preset as soil_preset
from ._params.wheel import Wheel as Wheel
from ._profile import StressProfile as StressProfile
from ._profile import stress_profile as stress_profile
from ._pytree import pytree_dataclass as pytree_dataclass
from ._records import finite_or_none as finite_or_none
from ._records import json_ready as json_ready
from ._records import true_runs as true_runs
from ._solver.implicit import solve_and_evaluate as solve_and_evaluate
from ._solver.root import first_root as first_root
from ._solver.root import first_root_newton as first_root_newton
from ._solver.root import first_root_secant as first_root_secant

__version__ = "0.1.0"
