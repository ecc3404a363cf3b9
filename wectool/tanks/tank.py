"""A built SPH tank: the case, settings, cut planes, hooks, gauges and bodies a Simulation
needs (:mod:`wectool.tanks.general` builds it from a spec: a scene file's own or a WaveBot
preset, :mod:`wectool.tanks.presets`), with a one-line description and its particle counts."""

from __future__ import annotations

from dataclasses import dataclass, field

from wectool.sph.generator import Case
from wectool.sph.runner import Simulation
from wectool.sph.settings import Settings


@dataclass
class Tank:
    """Everything a :class:`Simulation` of a tank needs, plus what it contains."""

    case: Case
    settings: Settings
    domain: tuple
    symmetry: list = field(default_factory=list)
    periodic: list = field(default_factory=list)
    hooks: list = field(default_factory=list)
    probes: list = field(default_factory=list)
    bodies: list = field(default_factory=list)
    description: str = ""
    recorded: list | None = None  # the bodies whose series a run writes (None: all)

    @property
    def written(self) -> list:
        """The bodies whose series a run writes."""
        return self.bodies if self.recorded is None else self.recorded

    def simulation(self) -> Simulation:
        return Simulation(self.case, self.settings, domain=self.domain, periodic=self.periodic,
                          symmetry=self.symmetry, hooks=self.bodies + self.hooks, probes=self.probes)

    @property
    def particles(self) -> tuple:
        """(fluid, boundary) particle counts."""
        nf = sum(len(f[0]) for f in self.case.fluid)
        return nf, sum(len(g[0]) for g in self.case.groups.values())
