"""Runners: what ``wectool run``, ``study`` and ``correct`` execute, on top of every model.

``METHODS`` maps a scene's method to its runner, ``run_scene(scene, out, hydro, **options)``
-> the written paths ``<out>/<scene>_<method>.h5`` and ``.png``; the SPH runner also takes
``resume`` and ``force``.
"""

from wectool.runners import cummins, frequency, sph

METHODS = {"frequency": frequency.run_scene, "cummins": cummins.run_scene, "sph": sph.run_scene}

__all__ = ["METHODS"]
