"""Level 4, the tanks: an SPH case built from a scene, and its run.

options (the [sph] table, presets), resources (particles, memory and disk before a run),
tank (a built tank: case, settings, hooks, bodies, gauges), spec (a tank described and
validated: a test = "tank" scene's [sph.tank], [sph.beach], [[sph.damping]],
[sph.wavemaker], [[sph.body]] and [[sph.gauge]] tables), presets (the WaveBot radiation and
wave tanks as specs), fill (the pre-compressed lattice), general (a spec built into a tank),
geometry (a scene's tank, and a run-time estimate), flume (a 2-D piston flume), run (the
tank built once, settled, run and recorded, with checkpoints).
"""
