"""Level 1, the domain: the objects every model shares, importing nothing above them.

errors (the error classes and range checks), atomicio (files that appear only when
complete), metrics (Willmott's d1, harmonic fits), hull and meshfiles (hull geometry, mesh
files and exact hydrostatics), device (hull + mass + DOFs), waves (dispersion, regular and
irregular seas, spectra), hydro (HydroData: the hydrodynamic coefficients and their files),
forces, signals and control (the force interface, prescribed force signals, PTO laws and
system identification), plots, resultstore and executors (sweep files and where points run).
"""
