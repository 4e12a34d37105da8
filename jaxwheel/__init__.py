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
from ._bekker import bekker_modulus as bekker_modulus
from ._bulldozing import bulldozing_force as bulldozing_force
from ._cache import enable_compilation_cache as enable_compilation_cache
from ._compile import compiler_options as compiler_options
from ._compile import jit as jit
from ._dynamic import Performance as Performance
from ._dynamic import solve_dynamic as solve_dynamic
from ._forces import SectionForces as SectionForces
from ._forces import section_forces as section_forces
from ._grousers import shear_radius as shear_radius
from ._inputs import cast_tree as cast_tree
from ._inputs import common_dtype as common_dtype
from ._inputs import prepare_inputs as prepare_inputs
from ._inputs import validate_inputs as validate_inputs
from ._lateral import LateralForces as LateralForces
from ._lateral import lateral_forces as lateral_forces
from ._load import GRAVITY as GRAVITY
from ._load import Load as Load
from ._load import gravity_value as gravity_value
from ._options import BRAKING_OPTIONS as BRAKING_OPTIONS
from ._options import DEFAULT_OPTIONS as DEFAULT_OPTIONS
from ._options import LATERAL_OPTIONS as LATERAL_OPTIONS
from ._options import TORQUE_OPTIONS as TORQUE_OPTIONS
from ._options import ModelOptions as ModelOptions
from ._presets import PAPER_PRESSURES as PAPER_PRESSURES
from ._presets import paper_case as paper_case
from ._presets import paper_soil as paper_soil
from ._presets import paper_wheel as paper_wheel
from ._profile import StressProfile as StressProfile
from ._profile import stress_profile as stress_profile
from ._program_store import cached_call as cached_call
from ._program_store import program_store_enabled as program_store_enabled
from ._pytree import pytree_dataclass as pytree_dataclass
from ._quadrature import gauss_legendre as gauss_legendre
from ._ranges import PARAMETER_RANGES as PARAMETER_RANGES
from ._ranges import TESTED_DOMAIN as TESTED_DOMAIN
from ._ranges import ParameterRange as ParameterRange
from ._records import finite_or_none as finite_or_none
from ._records import json_ready as json_ready
from ._records import true_runs as true_runs
from ._results import REASONS as REASONS
from ._results import Reason as Reason
from ._results import reason_codes as reason_codes
from ._root import first_root as first_root
from ._root import first_root_newton as first_root_newton
from ._root import first_root_secant as first_root_secant
from ._slip_sinkage import sinkage_exponent as sinkage_exponent
from ._soil import SOIL_3D_FIELDS as SOIL_3D_FIELDS
from ._soil import Soil as Soil
from ._soil_library import SOILS as SOILS
from ._soil_library import SoilRecord as SoilRecord
from ._soil_library import soil_preset as soil_preset
from ._static import StaticState as StaticState
from ._static import solve_static as solve_static
from ._stress import SECTION_NAMES as SECTION_NAMES
from ._stress import ContactGeometry as ContactGeometry
from ._stress import contact_geometry as contact_geometry
from ._validate import check_range as check_range
from ._validate import is_concrete as is_concrete
from ._validity import Validity as Validity
from ._vjp_pair import VjpStructure as VjpStructure
from ._vjp_pair import compiled_vjp_pair as compiled_vjp_pair
from ._wheel import Wheel as Wheel

__version__ = "0.1.0"
