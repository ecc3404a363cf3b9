"""Level 3, the fast model: linear potential-flow heave dynamics from BEM coefficients.

coefficients (A, B, X interpolated from a HydroData), frequency (impedance, responses,
power, optimal control), radiation (impulse response, A_inf, the fitted radiation state
space), closed_loop (the PI loop as an LTI system), cummins (the time-domain solver), gains
(k_pto x b_pto studies with a stability verdict per point) and constrained (optimal control
under PTO force and stroke limits, by harmonic balance).
"""

from wectool.fast.coefficients import Correction, HeaveCoefficients
from wectool.fast.cummins import Cummins, TimeSeries
from wectool.fast.frequency import FrequencyModel
from wectool.fast.radiation import fit_radiation

__all__ = ["Correction", "Cummins", "FrequencyModel", "HeaveCoefficients", "TimeSeries", "fit_radiation"]
