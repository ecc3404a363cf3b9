"""PTO laws and controllers (closed loop on the float's heave and velocity) and their system
identification; the prescribed force signals are in :mod:`wectool.domain.signals`."""

from wectool.domain.control.laws import PIController

__all__ = ["PIController"]
