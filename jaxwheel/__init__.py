"""jaxwheel: differentiable terramechanics of flexible and rigid wheels on deformable soil.

Implements the wheel–soil model of "Modeling of Flexible and Rigid Wheels for
Exploration Rover on Rough Terrain" (static deflection and sinkage, three-section
contact patch, drawbar pull, torque and tractive efficiency), read as docs/model.md
records, in JAX: jit-compiled, vmapped over slips and designs, and reverse-mode
differentiable through its solvers by implicit differentiation.
"""

from ._evaluate import performance as performance
from ._evaluate import static_state as static_state
from ._evaluate import sweep as sweep
from ._forces import SectionForces as SectionForces
from ._load import GRAVITY as GRAVITY
from ._load import Load as Load
from ._load import gravity_value as gravity_value
from ._options import BRAKING_OPTIONS as BRAKING_OPTIONS
from ._options import TORQUE_OPTIONS as TORQUE_OPTIONS
from ._options import ModelOptions as ModelOptions
from ._performance import Performance as Performance
from ._presets import PAPER_PRESSURES as PAPER_PRESSURES
from ._presets import paper_case as paper_case
from ._presets import paper_soil as paper_soil
from ._presets import paper_wheel as paper_wheel
from ._profile import StressProfile as StressProfile
from ._profile import stress_profile as stress_profile
from ._soil import Soil as Soil
from ._soil_library import SOILS as SOILS
from ._soil_library import SoilRecord as SoilRecord
from ._soil_library import soil_preset as soil_preset
from ._static import StaticState as StaticState
from ._validity import Validity as Validity
from ._wheel import Wheel as Wheel

__version__ = "0.1.0"
