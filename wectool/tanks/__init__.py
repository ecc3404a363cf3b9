"""Level 4, the tanks: an SPH case built from a scene, and its run.

options (the [sph] table, presets), resources (particles, memory and disk before a run),
geometry (the radiation, wave and flume tanks around a Device hull), flume (a 2-D piston
flume), run (the tank built once, settled, run and recorded, with checkpoints).
"""
