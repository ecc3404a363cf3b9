"""Level 6, the hybrid layer: the only place where SPH runs and the fast model meet.

comparison (an SPH run against the Cummins prediction: d1, amplitudes, figure), correction
(the viscous correction fitted to SPH runs), validity (where the linear model holds),
design (design-space sweeps of the corrected fast model) and speedaccuracy (every method's
cost against its error).
"""
