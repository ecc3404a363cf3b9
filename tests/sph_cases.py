"""Small 2D/3D SPH cases of the SPH tests: the validation cases' still-water tank and dam
break (:mod:`wectool.validation.cases`), and the fluid's speeds."""

from wectool.validation.cases import dambreak_case, tank_case
from wectool.validation.cases import fluid_speeds as speeds

__all__ = ["dambreak_case", "speeds", "tank_case"]
