"""Wavemakers (piston and flap) with active absorption (AWAS), as runner hooks.

A paddle is a boundary group moved rigidly by a hook: a piston translates in x, a flap
rotates about a horizontal hinge (y axis). Its displacement at the still-water level is
X(t) = sum_n Re(X_n exp(i omega_n t)) from the target components (complex elevation
amplitudes a_n at x = 0 of the tank frame, waves in +x; :mod:`wavetheory`): each
component gets the first-order transfer function of its paddle (piston or flap, Biesel
1951), the paddle velocity in phase with the progressive elevation at the rest face x0:
X_n = -i*(S/H)_n*a_n*exp(-i*k_n*x0). ``order=2`` (piston or flap, regular waves) adds the
second-order motion X2 that generates the Stokes bound harmonic without a spurious free
one (Madsen 1971, Schaffer 1996). The motion starts at ``start`` [s] and is ramped over
``ramp`` [s], r = (1 - cos(pi*(t - start)/ramp))/2 (r^2 on the second order); phases stay
referenced at t = 0. Stroke, velocity and acceleration limits are checked on the nominal
motion before the run (exceeded: SceneError) and on the corrected motion during it (a
RuntimeWarning; the motion is never clipped).

Active absorption (AWAS, after Altomare et al. 2017, Schaffer & Klopman 2000): the free
surface is measured every step at a gauge a short distance d in front of the paddle (the
kernel-sum surface of :mod:`output`, on a column around the still-water level z_swl,
relative to the level measured there at the start); the error e = eta_target(x0 + d) -
eta_measured (the target is the full linear modal solution at the gauge: progressive +
evanescent, plus the bound second harmonic with ``order=2``) is delayed by d/c (a
reflected wave passes the gauge that much before it reaches the paddle; c = phase speed
at the peak), low-pass filtered (first order, time constant tau_f) and corrects the
paddle velocity at the still-water level, u_corr = G*e_f, with the shallow-water linear
gain G = sqrt(g/h)/f_mean (a wave travelling in -x carries the depth-mean velocity
-sqrt(g/h)*eta; f_mean is the depth-mean of the paddle's displacement profile: 1 for a
piston, 1/2 for a flap hinged on the floor) or, with ``gain="peak"``, the linear gain
omega*S/H at the peak frequency (the velocity that generates, hence absorbs, a wave of
unit amplitude; sqrt(g/h)/f_mean is its shallow-water limit, 15 % above it at
kh = 1.16). Drift correction (on by default): the slow mean of the error (a low-pass
over tau_d; set-down and the bias of the measured surface are ~0.03 H) is removed and
the integrated correction x_corr leaks back to zero over tau_d,
u_corr = G*(e_f - <e_f>_tau_d) - x_corr/tau_d, so the paddle stays centred.

Breaking at the paddle (``watch_breaking``, on by default): the same gauge (set up alike
without absorption) feeds a wave-by-wave watch (:class:`~wectool.sph.stability.BreakingWatch`)
that warns once per run (:class:`~wectool.sph.stability.PaddleWaveBreaking`) when a wave
there is higher than Miche's limit 0.142 tanh(kh) L of its period or its column shows
water over air (an overturning surface).

Use (a hook of :class:`runner.Simulation`)::

    pad = Piston.from_wave("piston", RegularWave(0.09, 1.54, depth=2.0), x0=0.0,
                           ramp=3.0, absorb=True)
    sim = Simulation(case, settings, hooks=[pad])
"""

from __future__ import annotations

import math
import warnings
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from wectool.domain.errors import SceneError, check_range
from wectool.domain.waves import GRAVITY, wavenumber
from wectool.sph.damping import full_step
from wectool.sph.output import column_sums, surface_height
from wectool.sph.stability import (
    ADVICE_BREAKING,
    BreakingWatch,
    PaddleWaveBreaking,
    overturned,
)
from wectool.sph.wavetheory import (
    Components,
    bound_coefficient,
    check_breaking,
    components,
    evanescent_wavenumbers,
    flap_stroke_ratio,
    focused_wave,
    gauge_transfer,
    second_order_solution,
    second_order_stroke,
    stroke_ratio,
    transfer,
)

__all__ = [
    "Components",
    "Flap",
    "Piston",
    "bound_coefficient",
    "check_breaking",
    "elevation",
    "evanescent_wavenumbers",
    "flap_stroke_ratio",
    "focused_wave",
    "gauge_transfer",
    "second_order_solution",
    "second_order_stroke",
    "stroke_ratio",
    "transfer",
]

LIMITS = ("max_displacement", "max_velocity", "max_acceleration")


def envelope(magnitudes) -> float:
    """Bound on |sum_n Re(c_n exp(i omega_n t))| from the magnitudes |c_n|: their sum for up
    to 200 components, else 4.5 rms (a random sea, Gaussian: the sum of a few thousand
    magnitudes is ~10 times its largest value)."""
    a = np.asarray(magnitudes, dtype=float)
    return float(a.sum() if len(a) <= 200 else 4.5 * math.sqrt(0.5 * np.sum(a * a)))


def _optional(name: str, value, low: float = 0.0):
    return None if value is None else check_range(name, value, low, low_open=True)


@dataclass
class Piston:
    """Piston paddle: boundary ``group`` (name or id) whose wetted face is at x = ``x0``
    [m] at rest, generating components ``omega`` [rad/s], ``amplitude`` (complex elevation
    amplitudes [m], phases at x = 0, t = 0) in water of ``depth`` [m] with its still-water
    level at z = ``still_water`` [m]; motion from ``start`` [s], ramped over ``ramp`` [s];
    ``order`` 1 or 2 (2: one regular component).

    Components below 1e-4 of the largest amplitude are dropped (they cost, not count).
    A single component steeper than H/L = 0.142 tanh(kh) (several: Hs over the peak
    wavelength) is refused. ``max_displacement`` [m] (from rest, at the still-water
    level), ``max_velocity`` [m/s], ``max_acceleration`` [m/s^2]: limits of the paddle
    (None: none), see the module doc.

    Absorption (``absorb=True``, from t = ``absorb_start`` [s]): gauge at
    ``gauge_distance`` [m] in front of the rest face (None: max(0.1*depth, 2h + max
    excursion + dp)) and at y = ``gauge_y`` (3D), ``gain`` [1/s] (None: the shallow-water
    sqrt(g/h)/f_mean; "peak": omega_p*(S/H)_p, the linear gain exact at the peak frequency),
    low-pass ``filter_time`` [s] (None: T_shortest/40 of the significant components),
    ``drift_correction`` (default True) with time scale ``drift_time`` [s] (None:
    5*T_peak), ``delay`` [s] applied to the error (None: d/c at the peak frequency).

    ``history`` collects (t, x_paddle, u_paddle, eta_target, eta_measured) on full steps
    when ``record`` is set (x and u at the still-water level). ``watch_breaking``: warn
    when a wave breaks at the gauge (module doc).
    """

    group: object
    x0: float
    omega: np.ndarray
    amplitude: np.ndarray
    depth: float
    ramp: float = 0.0
    absorb: bool = False
    gauge_distance: float | None = None
    gain: float | str | None = None
    filter_time: float | None = None
    drift_time: float | None = None
    delay: float | None = None
    gauge_y: float = 0.0
    g: float = GRAVITY
    record: bool = False
    history: list = field(default_factory=list)
    still_water: float = 0.0
    start: float = 0.0
    order: int = 1
    drift_correction: bool = True
    absorb_start: float = 0.0
    max_displacement: float | None = None
    max_velocity: float | None = None
    max_acceleration: float | None = None
    watch_breaking: bool = True

    def __post_init__(self):
        self.omega = np.atleast_1d(np.asarray(self.omega, dtype=float))
        self.amplitude = np.atleast_1d(np.asarray(self.amplitude, dtype=complex))
        if self.omega.shape != self.amplitude.shape or self.omega.ndim != 1 or not len(self.omega):
            raise SceneError("wavemaker", "omega and amplitude must be 1-D, non-empty and of the same length")
        if not (np.all(np.isfinite(self.omega)) and np.all(np.isfinite(self.amplitude))):
            raise SceneError("wavemaker", "component frequencies and amplitudes must be finite")
        if isinstance(self.depth, (int, float)) and not math.isfinite(self.depth):
            raise SceneError("depth", "a wavemaker needs a finite water depth")
        check_range("depth", self.depth, 0.0, low_open=True)
        for name in ("x0", "still_water", "gauge_y"):
            check_range(f"wavemaker.{name}", getattr(self, name))
        for name in ("ramp", "start", "absorb_start"):
            check_range(f"wavemaker.{name}", getattr(self, name), 0.0)
        for name in LIMITS:
            _optional(f"wavemaker.{name}", getattr(self, name))
        for name in ("absorb", "drift_correction", "record", "watch_breaking"):
            if not isinstance(getattr(self, name), bool):
                raise SceneError(f"wavemaker.{name}", f"expected True or False, got {getattr(self, name)!r}")
        if self.order not in (1, 2) or isinstance(self.order, bool):
            raise SceneError("wavemaker.order", f"{self.order!r}; allowed 1 or 2")
        self._check_absorption_options()
        if np.any(self.omega <= 0):
            raise SceneError("wavemaker.omega", "component frequencies must be > 0")
        keep = np.abs(self.amplitude) > 1e-4 * np.abs(self.amplitude).max(initial=0.0)
        self.omega, self.amplitude = self.omega[keep], self.amplitude[keep]  # negligible ones cost
        self.hinge_height = self._hinge_height()
        self.k = wavenumber(self.omega, self.depth, self.g)
        self._check_steepness()
        self.a0 = self.amplitude * np.exp(-1j * self.k * self.x0)  # at the paddle face
        ratio = transfer(self.omega, self.depth, self.hinge_height, self.g)
        self.stroke = -1j * self.a0 * ratio  # X_n [m]
        self.stroke2 = 0.0j
        if self.order == 2:
            if len(self.omega) != 1:
                raise SceneError("wavemaker.order", "second-order generation is for a regular wave (one "
                                 "component)")
            self.stroke2 = second_order_stroke(self.a0[0], self.omega[0], self.depth, self.g,
                                               hinge=self.hinge_height)
        self._check_limits()
        self._ready = False
        self.x_corr = self.u_corr = self.err_f = self.err_mean = 0.0
        self._u_last = self._t_last = None
        self._warned = set()
        self._watch = None

    def _check_absorption_options(self) -> None:
        if self.gain is not None and self.gain != "peak":
            _optional("wavemaker.gain", self.gain)
        for name in ("gauge_distance", "filter_time"):
            _optional(f"wavemaker.{name}", getattr(self, name))
        if self.delay is not None:
            check_range("wavemaker.delay", self.delay, 0.0)
        if self.drift_time is not None:
            if isinstance(self.drift_time, (int, float)) and math.isinf(self.drift_time):
                raise SceneError("wavemaker.drift_time", "must be finite; drift_correction=False turns "
                                 "the drift correction off")
            _optional("wavemaker.drift_time", self.drift_time)
            if not self.drift_correction:
                raise SceneError("wavemaker.drift_time", "given with drift_correction=False")

    def _check_steepness(self) -> None:
        a = np.abs(self.amplitude)
        ip = int(np.argmax(a))
        if len(a) == 1:
            check_breaking(2 * a[0], float(self.k[0]), self.depth)
        else:
            check_breaking(4 * math.sqrt(0.5 * np.sum(a * a)), float(self.k[ip]), self.depth, "waves.hs")

    def _hinge_height(self):
        """Hinge height above the floor [m] (None: a piston)."""
        return

    @classmethod
    def from_wave(cls, group, wave, x0: float = 0.0, **kwargs):
        """A paddle for a :class:`RegularWave`, :class:`IrregularWave` or
        :class:`Components` (finite depth)."""
        c = components(wave)
        return cls(group, x0, c.omega, c.amplitudes, c.depth, g=c.g, **kwargs)

    # -- nominal motion -------------------------------------------------------------------

    def _ramp(self, t):
        """Ramp r and dr/dt at time t (0 before ``start``)."""
        tau = t - self.start
        if tau <= 0:
            return (1.0, 0.0) if self.ramp <= 0 and tau == 0 else (0.0, 0.0)
        if self.ramp <= 0 or tau >= self.ramp:
            return 1.0, 0.0
        s = math.pi / self.ramp
        return 0.5 * (1 - math.cos(s * tau)), 0.5 * s * math.sin(s * tau)

    def nominal(self, t: float):
        """Nominal (target) paddle displacement [m] and velocity [m/s] at the still-water
        level at time t."""
        r, dr = self._ramp(t)
        if r == 0.0 and dr == 0.0:
            return 0.0, 0.0
        e = np.exp(1j * self.omega * t)
        x = float(np.real(self.stroke @ e))
        u = float(np.real((1j * self.omega * self.stroke) @ e))
        xn, un = r * x, r * u + dr * x
        if self.order == 2:
            e2 = self.stroke2 * np.exp(2j * self.omega[0] * t)
            x2, u2 = float(np.real(e2)), float(np.real(2j * self.omega[0] * e2))
            xn, un = xn + r * r * x2, un + r * r * u2 + 2 * r * dr * x2
        return xn, un

    @property
    def max_excursion(self) -> float:
        """Bound on the nominal displacement [m]: sum of |X_n| (up to 200 components),
        else 4.5 rms (a random sea)."""
        return self._bound(0)

    @property
    def crest(self) -> float:
        """Bound on the target elevation [m] (:func:`envelope` of the component amplitudes)."""
        return envelope(np.abs(self.amplitude))

    def _bound(self, power: int) -> float:
        b = envelope(np.abs(self.stroke) * self.omega**power)
        return b + abs(self.stroke2) * (2 * float(self.omega[0])) ** power

    def motion_extremes(self) -> dict:
        """Largest |displacement| [m], |velocity| [m/s], |acceleration| [m/s^2] of the nominal
        motion: sampled (T_shortest/40) over the ramp and the longest period for up to 200
        components, else the 4.5 rms bound of a random sea."""
        if len(self.omega) > 200:
            return dict(zip(LIMITS, (self._bound(p) for p in range(3))))
        dt = 2 * math.pi / self.omega.max() / (40 * self.order)
        t = self.start + np.arange(0.0, self.ramp + 2 * math.pi / self.omega.min() + dt, dt)
        xu = np.array([self.nominal(ti) for ti in t]) if len(t) < 200_000 else None
        if xu is None:
            return dict(zip(LIMITS, (self._bound(p) for p in range(3))))
        acc = np.gradient(xu[:, 1], dt)
        return dict(zip(LIMITS, (float(np.abs(v).max()) for v in (xu[:, 0], xu[:, 1], acc))))

    def _check_limits(self) -> None:
        if all(getattr(self, n) is None for n in LIMITS):
            return
        for name, value in self.motion_extremes().items():
            limit = getattr(self, name)
            if limit is not None and value > limit:
                raise SceneError(f"wavemaker.{name}", f"the wave needs {value:.4g} (units of SI), above the "
                                 f"paddle's limit {limit:.4g}: a smaller or longer wave, a longer ramp, or "
                                 "a paddle with more stroke")

    @property
    def peak_period(self) -> float:
        return float(2 * math.pi / self.omega[np.argmax(np.abs(self.amplitude))])

    # -- absorption -----------------------------------------------------------------------

    def profile_mean(self) -> float:
        """Depth-mean of the paddle's displacement profile f (1 at the still-water level)."""
        return 1.0

    def _setup_gauge(self, sim) -> bool:
        """The surface gauge in front of the paddle (distance, column, still-water offset);
        False where it finds no free surface near the still-water level."""
        h_k, dp = sim.settings.h, sim.settings.dp
        if self.gauge_distance is None:
            self.gauge_distance = max(0.1 * self.depth, 2 * h_k + self.max_excursion + dp)
        span = max(0.25 * self.depth, 3.0 * float(np.abs(self.amplitude).sum()), 4 * h_k)
        lo = self.still_water - min(span, self.depth - dp)
        self.gauge_z = np.arange(lo, self.still_water + span, 0.25 * dp)
        # the kernel-sum surface of still water lies ~0.1 dp below it: measure from it
        self.eta_offset = elevation(sim, self.x0 + self.gauge_distance, self.gauge_z, self.gauge_y)
        return bool(math.isfinite(self.eta_offset) and self.gauge_z[0] < self.eta_offset < self.gauge_z[-1]
                    and abs(self.eta_offset - self.still_water) < 2 * dp)

    def _setup(self, sim) -> None:
        """Gauge, absorption and breaking watch at the first call."""
        if not (self.absorb or self.watch_breaking):
            return
        found = self._setup_gauge(sim)
        if not found:
            x = self.x0 + self.gauge_distance
            where = (f"the surface gauge at x = {x:.4g} m finds the free surface at {self.eta_offset:.4g} m, not at "
                     f"the still-water level z = {self.still_water:.4g} m given to the wavemaker")
            if self.absorb:
                raise SceneError("wavemaker.still_water", f"{where}: set still_water to the tank's water level "
                                 "(and depth to its depth there)")
            warnings.warn(f"wavemaker {self.group!r}: {where}; breaking at the paddle is not watched",
                          RuntimeWarning, stacklevel=3)
        elif self.watch_breaking:
            self._watch = BreakingWatch(self.depth, 0.5 * sim.settings.dp, self.g)
        if self.absorb:
            self._setup_absorption()

    def _setup_absorption(self) -> None:
        if self.gain is None:
            self.gain = math.sqrt(self.g / self.depth) / self.profile_mean()
        elif self.gain == "peak":  # omega*S/H: the linear absorption gain, exact at the peak
            wp = float(self.omega[np.argmax(np.abs(self.amplitude))])
            self.gain = wp * float(transfer(wp, self.depth, self.hinge_height, self.g))
        sig = np.abs(self.amplitude) >= 0.05 * np.abs(self.amplitude).max()
        if self.filter_time is None:
            self.filter_time = 2 * math.pi / self.omega[sig].max() / 40.0
        if self.drift_time is None and self.drift_correction:
            self.drift_time = 5.0 * self.peak_period
        if self.delay is None:  # the reflected wave reaches the face d/c after the gauge
            kp = float(self.k[np.argmax(np.abs(self.amplitude))])
            wp = float(self.omega[np.argmax(np.abs(self.amplitude))])
            self.delay = self.gauge_distance * kp / wp
        self._errors = deque()
        d = self.gauge_distance
        self.gauge_amp = self.a0 * np.array([gauge_transfer(w, self.depth, d, g=self.g, hinge=self.hinge_height)
                                             for w in self.omega])
        self.gauge_amp2 = None  # bound second harmonic at the gauge (order 2)
        if self.order == 2:
            k = float(self.k[0])
            self.gauge_amp2 = self.a0[:1] ** 2 * bound_coefficient(k, self.depth) * np.exp(-2j * k * d)

    def _delayed_error(self, t: float) -> float:
        """Error at time t (linear interpolation in the recorded history; 0 before it)."""
        e = self._errors
        while len(e) > 1 and e[1][0] <= t:
            e.popleft()
        if e[0][0] >= t:
            return e[0][1] if e[0][0] == t else 0.0
        (t0, e0), (t1, e1) = e[0], e[1]
        return e0 + (e1 - e0) * (t - t0) / (t1 - t0)

    def target_at_gauge(self, t: float) -> float:
        """Target elevation [m] at the gauge (ramped linear modal solution, plus the bound
        second harmonic with order 2)."""
        r = self._ramp(t)[0]
        eta = r * float(np.real(self.gauge_amp @ np.exp(1j * self.omega * t)))
        if self.order == 2:
            eta += r * r * float(np.real(self.gauge_amp2[0] * np.exp(2j * self.omega[0] * t)))
        return eta

    def _absorb(self, sim, t: float, dt: float, eta_m: float) -> float:
        eta_t = self.target_at_gauge(t)
        if t < self.absorb_start:
            return eta_t
        self._errors.append((t, eta_t - eta_m if math.isfinite(eta_m) else 0.0))
        err = self._delayed_error(t - self.delay)
        self.err_f += (err - self.err_f) * dt / (self.filter_time + dt)
        if self.drift_correction:
            self.err_mean += (self.err_f - self.err_mean) * dt / (self.drift_time + dt)
            self.u_corr = self.gain * (self.err_f - self.err_mean) - self.x_corr / self.drift_time
        else:
            self.u_corr = self.gain * self.err_f
        self.x_corr += self.u_corr * dt
        return eta_t

    def _watch_limits(self, t: float, x: float, u: float) -> None:
        """Warn (once per limit) when the corrected motion passes a paddle limit."""
        acc = None
        if self._t_last is not None and t > self._t_last:
            acc = (u - self._u_last) / (t - self._t_last)
        self._t_last, self._u_last = t, u
        for name, value in zip(LIMITS, (x, u, acc)):
            limit = getattr(self, name)
            if limit is not None and value is not None and abs(value) > limit and name not in self._warned:
                self._warned.add(name)
                warnings.warn(f"wavemaker {self.group!r}: {name} {abs(value):.4g} at t = {t:.4g} s exceeds the "
                              f"limit {limit:.4g} (absorption correction; the motion is not clipped)",
                              RuntimeWarning, stacklevel=2)

    def _watch_breaking(self, sim, t: float, sums) -> None:
        """Feed the gauge's surface to the breaking watch; warn once per run."""
        eta = surface_height(sums, self.gauge_z) - self.eta_offset
        wave = self._watch.update(t, eta)
        over = overturned(sums, self.gauge_z, sim.settings.dp)
        if "breaking" in self._warned or (wave is None and over == 0.0):
            return
        self._warned.add("breaking")
        where = f"wavemaker {self.group!r}, its surface gauge at x = {self.x0 + self.gauge_distance:.4g} m"
        if wave is not None:
            height, period, limit = wave
            k = float(wavenumber(2 * math.pi / period, self.depth, self.g))
            message = (f"a wave of height {height:.4g} m (crest to trough, period {period:.4g} s) at the paddle is "
                       f"above Miche's breaking limit 0.142 tanh(kh) L = {limit:.4g} m (L = {2 * math.pi / k:.4g} m, "
                       f"kh = {k * self.depth:.3g}, depth {self.depth:.4g} m): it breaks there")
        else:
            height, limit = over, math.nan
            message = f"the surface at the paddle overturns ({over:.4g} m of water over air): the wave breaks there"
        warnings.warn(PaddleWaveBreaking(message, ADVICE_BREAKING, t=t, where=where, height=height, limit=limit),
                      stacklevel=3)

    # -- checkpoints ----------------------------------------------------------------------

    STATE = ("_ready", "x_corr", "u_corr", "err_f", "err_mean", "gauge_distance", "gain",
             "filter_time", "drift_time", "delay", "gauge_amp", "gauge_amp2", "gauge_z", "eta_offset")

    def state(self) -> dict:
        """Absorption state: the correction, its filters, the delayed-error history, the
        gauge set-up (with its still-water offset), and the recorded history."""
        from wectool.sph.checkpoint import attrs_state

        out = attrs_state(self, self.STATE)
        if hasattr(self, "_errors"):
            out["errors"] = np.array(self._errors, float).reshape(-1, 2)
        out["history"] = np.array(self.history, float).reshape(-1, 5)
        if self._watch is not None:
            out["watch"] = self._watch.state()
        out["warned"] = ",".join(sorted(self._warned))
        return out

    def restore(self, state: dict) -> None:
        from wectool.sph.checkpoint import attrs_restore

        attrs_restore(self, state, self.STATE)
        if "errors" in state:
            self._errors = deque((float(t), float(e)) for t, e in state["errors"])
        self.history = [tuple(float(v) for v in row) for row in state["history"]]
        self._watch = None
        if "watch" in state:
            self._watch = BreakingWatch(self.depth, math.nan, self.g)  # band from the state
            self._watch.restore(state["watch"])
        self._warned = set(filter(None, state.get("warned", "").split(",")))

    # -- the hook -------------------------------------------------------------------------

    def _move(self, sim, x: float, u: float) -> None:
        """Place the paddle group for displacement x and velocity u at the still-water level."""
        if getattr(sim, "device", None) is not None:  # the CUDA backend: placed on the device
            sim.device.translate(sim, self.group, (x, 0.0, 0.0), (u, 0.0, 0.0), (1, 0, 0))
            return
        p = sim.particles
        idx = sim.group_index(self.group)
        p.pos[0, idx] = p.ref[0, idx] + x
        p.vel[0, idx] = u

    def __call__(self, sim, t: float, dt: float) -> None:
        if not self._ready:
            self._setup(sim)
            self._ready = True
        full = full_step(sim, t)
        eta_t = eta_m = math.nan
        if full and (self.absorb or self._watch is not None):
            sums = column_sums(sim, self.x0 + self.gauge_distance, self.gauge_z, self.gauge_y)
            if self.absorb:
                eta_m = surface_height(sums, self.gauge_z) - self.eta_offset
                eta_t = self._absorb(sim, t, dt, eta_m)
            if self._watch is not None:
                self._watch_breaking(sim, t, sums)
        x, u = self.nominal(t)
        # predictor stage: extrapolate the correction over the half step
        xc = self.x_corr if full else self.x_corr + self.u_corr * dt
        x, u = x + xc, u + self.u_corr
        self._move(sim, x, u)
        if full:
            self._watch_limits(t, x, u)
        if self.record and full:
            self.history.append((t, x, u, eta_t, eta_m))


@dataclass
class Flap(Piston):
    """Flap paddle: boundary ``group`` rotating about a horizontal hinge (the y axis) at
    (``x0``, ``hinge``) — ``hinge`` [m] is the hinge's elevation z in the tank frame (None:
    on the floor, still_water - depth; below the floor allowed; it must lie below the
    still-water level). The displacement X at the still-water level sets the angle
    theta = atan(X/(z_swl - z_hinge)); the particles (and their mDBC ghost vectors)
    rotate rigidly from their rest positions (the face is then x = X f(z) exactly, the
profile of the theory). Other options as :class:`Piston`."""

    hinge: float | None = None

    STATE = Piston.STATE + ("_ghost0",)

    def _hinge_height(self):
        floor = self.still_water - self.depth
        z_h = floor if self.hinge is None else check_range("wavemaker.hinge", self.hinge)
        if not z_h < self.still_water:
            raise SceneError("wavemaker.hinge", f"hinge at z = {z_h:g} m is not below the still-water level "
                             f"z = {self.still_water:g} m")
        return z_h - floor

    def profile_mean(self) -> float:
        s_h, h = self.hinge_height, self.depth
        s0 = max(s_h, 0.0)
        return ((h - s_h) ** 2 - (s0 - s_h) ** 2) / (2 * (h - s_h) * h)

    def _move(self, sim, x: float, u: float) -> None:
        p = sim.particles
        idx = sim.group_index(self.group)
        if getattr(self, "_ghost0", None) is None:
            self._ghost0 = p.ghost[:, idx].copy()
        arm = self.depth - self.hinge_height  # hinge to still-water level
        z_h = self.still_water - arm
        theta = math.atan2(x, arm)
        omega = u * arm / (arm * arm + x * x)
        c, s = math.cos(theta), math.sin(theta)
        rx, rz = p.ref[0, idx] - self.x0, p.ref[2, idx] - z_h
        dx, dz = c * rx + s * rz, -s * rx + c * rz
        p.pos[0, idx] = self.x0 + dx
        p.pos[2, idx] = z_h + dz
        p.vel[0, idx] = omega * dz
        p.vel[2, idx] = -omega * dx
        gx, gz = self._ghost0[0], self._ghost0[2]
        p.ghost[0, idx] = c * gx + s * gz
        p.ghost[2, idx] = -s * gx + c * gz


def elevation(sim, x: float, z, y: float = 0.0) -> float:
    """Free-surface elevation [m] at (x, y): highest z of the column ``z`` (ascending)
    where the fluid kernel sum crosses 0.5 (the :class:`output.Probe` method, on a short
    column for speed); nan where the column holds no fluid."""
    return surface_height(column_sums(sim, x, z, y), z)
