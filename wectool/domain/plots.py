"""Figures (matplotlib, Agg backend, written to PNG). SI units on every axis."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def time_series(ts, path, title: str = "") -> Path:
    """Heave, velocity and the forces on the float of a Cummins TimeSeries."""
    plt = _pyplot()
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(9, 7))
    ax[0].plot(ts.t, ts.z)
    ax[0].set_ylabel("z [m]")
    ax[1].plot(ts.t, ts.v)
    ax[1].set_ylabel("v [m/s]")
    for name in ("f_exc", "f_ext", "f_pto", "f_rad"):
        y = getattr(ts, name)
        if np.any(y != 0):
            ax[2].plot(ts.t, y, label=name, lw=0.8)
    ax[2].legend(loc="upper right", fontsize=8)
    ax[2].set_ylabel("force [N]")
    ax[2].set_xlabel("t [s]")
    ax[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def response_spectrum(freq_hz, zi, path, title: str = "", z=None, power=None) -> Path:
    """Impedance Re/Im [N s/m] (and heave amplitude [m] if given) over frequency [Hz]."""
    plt = _pyplot()
    n = 2 if z is None else 3
    fig, ax = plt.subplots(n, 1, sharex=True, figsize=(8, 2.6 * n))
    ax[0].plot(freq_hz, np.real(zi), ".-")
    ax[0].set_ylabel("Re Zi [N s/m]")
    ax[1].plot(freq_hz, np.imag(zi), ".-")
    ax[1].axhline(0.0, color="k", lw=0.5)
    ax[1].set_ylabel("Im Zi [N s/m]")
    if z is not None:
        ax[2].plot(freq_hz, np.abs(z), ".-")
        ax[2].set_ylabel("|z| [m]")
    ax[-1].set_xlabel("f [Hz]")
    ax[0].set_title(title + ("" if power is None else f"  (mean absorbed power {power:.3g} W)"))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def gain_contour(study, path, title: str = "") -> Path:
    """Mean absorbed power over (k_pto, b_pto), unstable region hatched, best point marked."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 5.5))
    kk, bb = np.meshgrid(study.k, study.b, indexing="ij")
    power = np.ma.masked_invalid(study.power)
    if power.count():
        levels = np.linspace(max(0.0, float(power.min())), float(power.max()), 21)
        if levels[-1] > levels[0]:
            cs = ax.contourf(kk, bb, power, levels=levels, cmap="viridis")
            fig.colorbar(cs, ax=ax, label="mean absorbed power [W]")
    unstable = (~study.stable).astype(float)
    if unstable.any():
        ax.contourf(kk, bb, unstable, levels=[0.5, 1.5], colors="none", hatches=["////"])
        ax.contour(kk, bb, unstable, levels=[0.5], colors="r", linewidths=1.0)
    k, b, p = study.best
    if np.isfinite(p):
        ax.plot(k, b, "r*", ms=12, label=f"best: k = {k:.4g} N/m, b = {b:.4g} N s/m, P = {p:.3g} W")
        ax.legend(loc="lower left", fontsize=8)
    ax.set_xlabel("k_pto [N/m]")
    ax.set_ylabel("b_pto [N s/m]")
    ax.set_title((title + "\n" if title else "") + "hatched: unstable closed loop; white: power <= 0", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def impedance_bode(freq_hz, curves: dict, path, points: dict | None = None, title: str = "") -> Path:
    """Bode plot of impedances: |Zi| [N s/m] and phase [deg] over f [Hz]; ``curves`` maps a
    label to Zi on ``freq_hz``, ``points`` a label to (f [Hz], Zi) measured points."""
    plt = _pyplot()
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 8))
    for label, zi in curves.items():
        ax[0].semilogy(freq_hz, np.abs(zi), label=label)
        ax[1].plot(freq_hz, np.degrees(np.angle(zi)), label=label)
        ax[2].plot(freq_hz, np.real(zi), label=label)
    for label, (f, zi) in (points or {}).items():
        f, zi = np.atleast_1d(f), np.atleast_1d(zi)
        ax[0].semilogy(f, np.abs(zi), "o", label=label)
        ax[1].plot(f, np.degrees(np.angle(zi)), "o", label=label)
        ax[2].plot(f, np.real(zi), "o", label=label)
    ax[0].set_ylabel("|Zi| [N s/m]")
    ax[1].set_ylabel("phase Zi [deg]")
    ax[1].axhline(0.0, color="k", lw=0.5)
    ax[2].set_ylabel("Re Zi [N s/m]")
    ax[2].set_xlabel("f [Hz]")
    ax[0].legend(fontsize=8)
    ax[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def design_sweep_chart(points: dict, results: dict, x: str, group: str, path, title: str = "") -> Path:
    """Best absorbed power [W] and resonance [Hz] of each design against hull parameter
    ``x``, one line per value of parameter ``group``."""
    plt = _pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for g in np.unique(points[group]):
        sel = points[group] == g
        order = np.argsort(points[x][sel])
        xs = points[x][sel][order]
        ax[0].plot(xs, results["best_power"][sel][order], "o-", label=f"{group} = {g:g}")
        ax[1].plot(xs, results["resonance_hz"][sel][order], "o-", label=f"{group} = {g:g}")
    ax[0].set_ylabel("best mean absorbed power [W]")
    ax[1].set_ylabel("resonance [Hz]")
    for a in ax:
        a.set_xlabel(f"{x} [m]")
        a.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def speed_accuracy(rows, path, title: str = "") -> Path:
    """Runtime (log x) against error (log y), one marker per method and setting; rows are
    wectool.hybrid.speedaccuracy.Row. Filled: amplitude error; open: 1 - d1."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5.5))
    markers = {}
    for r in rows:
        m = markers.setdefault(r.method, "osD^vP*X"[len(markers) % 8])
        color = f"C{list(markers).index(r.method)}"
        for value, filled in ((r.amplitude_error, True), (r.one_minus_d1, False)):
            if np.isfinite(value) and value > 0:
                ax.loglog(r.runtime, value, m, color=color, mfc=color if filled else "none", ms=8)
    _labels_apart(ax, [(r.runtime, max(r.amplitude_error, 1e-6), f"{r.method}: {r.setting}") for r in rows])
    ax.set_xlabel("runtime [s]")
    ax.set_ylabel("error against the reference [-] (filled: amplitude, open: 1 - d1)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def _labels_apart(ax, points, fontsize: float = 7.0):
    """Label each (x, y, text) point just above right of it (left of it where the label would
    leave the axes), moving a label down a line at a time while it would overlap one already
    placed (labels of near-equal runtimes and errors otherwise print over each other)."""
    ax.autoscale_view()
    to_points = 72.0 / ax.figure.dpi
    right = ax.bbox.x1 * to_points
    line, char = 1.3 * fontsize, 0.6 * fontsize  # [pt] a label's height and mean character width
    pad = 4.0  # [pt] from the point to its label
    placed = []  # (x0, x1, y) of each label [pt]
    for x, y, text in sorted(points, key=lambda p: -p[1]):
        px, py = (v * to_points for v in ax.transData.transform((x, y)))
        width = char * len(text)
        dx = -pad if px + pad + width > right else pad
        x0, dy = px + dx - (width if dx < 0 else 0.0), pad
        while any(x0 < b1 and b0 < x0 + width and abs(py + dy - by) < line for b0, b1, by in placed):
            dy -= line
        placed.append((x0, x0 + width, py + dy))
        ax.annotate(text, (x, y), fontsize=fontsize, xytext=(dx, dy), textcoords="offset points",
                    ha="right" if dx < 0 else "left")


def validity_map(vmap, path, title: str = "") -> Path:
    """Error of the linear and the corrected fast model against the reference over forcing
    frequency [Hz] x amplitude [N] (wectool.hybrid.validity.ValidityMap): colour = error, red line
    = the threshold, hatched = SPH unreliable (heave below dp), markers = SPH records."""
    plt = _pyplot()
    from matplotlib.colors import LogNorm

    fig, ax = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    ff, aa = np.meshgrid(vmap.frequency, vmap.amplitude)
    finite = np.concatenate([vmap.err_linear[np.isfinite(vmap.err_linear)], vmap.err_corrected[np.isfinite(vmap.err_corrected)]])
    lo = max(float(np.min(finite)) if finite.size else 1e-4, 1e-4)
    hi = max(float(np.max(finite)) if finite.size else 1.0, 10 * lo, 2 * vmap.threshold)
    norm = LogNorm(lo, hi)
    for k, (name, err, col) in enumerate((("linear (potential flow)", vmap.err_linear, 3),
                                         ("corrected linear", vmap.err_corrected, 4))):
        a = ax[k]
        pc = a.pcolormesh(ff, aa, np.ma.masked_invalid(err), norm=norm, cmap="viridis", shading="nearest")
        if np.nanmax(err, initial=0) > vmap.threshold > np.nanmin(err, initial=np.inf):
            a.contour(ff, aa, err, levels=[vmap.threshold], colors="r", linewidths=1.5)
        bad = vmap.sph_unreliable.astype(float)
        if bad.any():
            a.contourf(ff, aa, bad, levels=[0.5, 1.5], colors="none", hatches=["xx"])
            a.contour(ff, aa, bad, levels=[0.5], colors="w", linewidths=1.0, linestyles="--")
        if len(vmap.sph):
            a.scatter(vmap.sph[:, 1], vmap.sph[:, 0], c=vmap.sph[:, col], norm=norm, cmap="viridis",
                      edgecolors="k", marker="o", s=70, label="SPH record (colour: error vs SPH)")
            a.legend(loc="lower right", fontsize=8)
        a.set_yscale("log")
        a.set_xlabel("forcing frequency [Hz]")
        a.set_title(f"{name}: |z - z_ref| / |z_ref|", fontsize=10)
    ax[0].set_ylabel("forcing amplitude [N]")
    fig.subplots_adjust(top=0.84, right=0.88, wspace=0.08)
    fig.colorbar(pc, cax=fig.add_axes([0.9, 0.11, 0.015, 0.73]), label="relative heave error [-]")
    dp = "" if vmap.dp is None else f"; hatched: heave amplitude < dp = {vmap.dp:g} m (SPH unreliable)"
    fig.suptitle((title + "\n" if title else "") + f"red: {100 * vmap.threshold:g} % departure from the nonlinear "
                 f"Cummins reference (drag, friction, nonlinear hydrostatics){dp}", fontsize=10)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
