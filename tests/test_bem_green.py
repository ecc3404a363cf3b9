"""Green functions of wectool.bem on their own, against independent references:
adaptive quadrature of the defining integrals, John's (1950) eigenfunction series, the
free-surface and bottom conditions, the far field, and the deep-water limit."""

import math

import numpy as np
import pytest
from scipy.integrate import dblquad, quad
from scipy.special import hankel2, j0, j1

from wectool.bem import green

G_ACC = 9.81


def pv_integral(X, Y, bessel):
    """PV int_0^inf exp(tY) J(tX)/(t - 1) dt by adaptive quadrature (Cauchy weight)."""
    f = lambda t: np.exp(t * Y) * bessel(t * X)  # noqa: E731
    a = quad(f, 0, 2, weight="cauchy", wvar=1.0, limit=400)[0]
    b = quad(lambda t: f(t) / (t - 1), 2, 60.0 / -Y, limit=2000)[0]
    return a + b


@pytest.mark.parametrize("X, Y", [(0.5, -0.3), (2.0, -1.0), (0.1, -3.0), (10.0, -5.0), (1e-3, -0.5), (3.0, -0.2)])
def test_w0_reference_against_quadrature(X, Y):
    w0, w0x = green._w0_reference(X, Y, green._GL_X, green._GL_W)
    rho = math.hypot(X, Y)
    # dW0/dX = -(int e^{tY} J1 dt + PV int e^{tY} J1/(t - 1) dt), int e^{tY} J1 = (1 + Y/rho)/X
    ref_x = -((1 + Y / rho) / X + pv_integral(X, Y, j1))
    assert w0 == pytest.approx(pv_integral(X, Y, j0), rel=1e-7, abs=1e-8)
    assert w0x == pytest.approx(ref_x, rel=1e-6, abs=1e-7)


def test_tabulated_w0_accuracy_over_the_whole_range():
    """Table + asymptotics vs the reference, relative to |W0| + 1/rho (the scale of G/2K),
    over small, intermediate, large and asymptotic arguments: better than 1e-4."""
    T = green.deep_table()
    rng = np.random.default_rng(3)
    pts = np.concatenate([
        np.c_[10 ** rng.uniform(-4, 0, 60), -(10 ** rng.uniform(-4, 0, 60))],
        np.c_[rng.uniform(0, 20, 80), -rng.uniform(0, 20, 80)],
        np.c_[rng.uniform(15, 60, 60), -rng.uniform(0, 40, 60)],
        np.c_[np.zeros(5), -np.geomspace(0.01, 30, 5)],
        np.c_[np.geomspace(0.01, 40, 5), np.zeros(5)],
    ])
    for X, Y in pts:
        w0, w0x = green._w0_reference(X, Y, green._GL_X, green._GL_W)
        a, ax, ej0, ej1 = green.deep_w0(X, Y, T)
        rho = math.hypot(X, Y)
        assert abs(a - w0) < 1e-4 * (abs(w0) + 1 / rho), (X, Y)
        assert abs(ax - w0x) < 1e-4 * (abs(w0x) + 1 / rho**2), (X, Y)
        assert ej0 == pytest.approx(math.exp(Y) * j0(X), abs=1e-6)
        assert ej1 == pytest.approx(math.exp(Y) * j1(X), abs=1e-6)


def test_rankine_panel_exact_against_quadrature():
    v = np.array([[0, 0, 0], [1, 0, 0], [1.2, 0.9, 0], [0.1, 1, 0]], float)
    n = np.array([0.0, 0.0, 1.0])
    for p in (np.array([0.3, 0.6, 0.2]), np.array([1.5, 0.5, -0.1]), np.array([0.5, 1.4, 0.4])):
        phi, g = green.rankine_panel(p, v, n)

        def integ(fn):
            # quad over the quadrilateral as the union of the triangles (0,1,2) and (0,2,3)
            tot = 0.0
            for a, b, c in ((v[0], v[1], v[2]), (v[0], v[2], v[3])):
                jac = abs(np.cross(b - a, c - a)[2])
                tot += dblquad(lambda t, s: fn(p - (a + s * (b - a) + t * (c - a))) * jac, 0, 1, 0,
                               lambda s: 1 - s, epsabs=1e-11)[0]
            return tot

        assert phi == pytest.approx(integ(lambda d: 1 / np.linalg.norm(d)), rel=1e-8)
        for k in range(3):
            ref = integ(lambda d: -d[k] / np.linalg.norm(d) ** 3)
            assert g[k] == pytest.approx(ref, rel=1e-7, abs=1e-9)


def test_deep_symmetry_and_free_surface_condition():
    omega = 4.0
    K = omega**2 / G_ACC
    x, xi = np.array([0.3, -0.2, -0.4]), np.array([-0.5, 0.6, -0.15])
    assert green.deep_green(x, xi, omega) == pytest.approx(green.deep_green(xi, x, omega), rel=1e-12)
    # K G - dG/dz = 0 on z = 0, one-sided 3-point difference in z
    for xf in (np.array([0.2, 0.1, 0.0]), np.array([2.5, 0.0, 0.0])):
        d = 1e-3
        f = [green.deep_green(xf - [0, 0, k * d], xi, omega) for k in range(3)]
        dgdz = (3 * f[0] - 4 * f[1] + f[2]) / (2 * d)
        assert abs(K * f[0] - dgdz) < 1e-4 * abs(K * f[0])


def test_deep_far_field_is_an_outgoing_wave():
    """exp(+i w t): G ~ -2 pi i K exp(Kv) H0^(2)(KR) (outgoing, exp(i(wt - kR)))."""
    omega = 3.0
    K = omega**2 / G_ACC
    for KR in (60.0, 150.0):
        x, xi = np.array([KR / K, 0.0, -0.1]), np.array([0.0, 0.0, -0.3])
        far = -2j * np.pi * K * np.exp(K * (x[2] + xi[2])) * hankel2(0, KR)
        assert abs(green.deep_green(x, xi, omega) - far) < 2e-3 * abs(far)


@pytest.mark.parametrize("f_hz", [0.2, 0.6, 1.2])
def test_finite_depth_against_john_series(f_hz):
    omega, h = 2 * np.pi * f_hz, 2.0
    for R, z, zeta in [(1.0, -0.1, -0.3), (0.6, -0.5, -0.2), (2.0, -0.05, -0.05), (1.5, -1.5, -0.1), (4.0, -0.3, -0.6)]:
        G = green.finite_depth_green(np.array([R, 0, z]), np.array([0, 0, zeta]), h, omega)
        J = green.john_series(R, z, zeta, omega, h)
        assert abs(G - J) < 1e-4 * abs(J), (R, z, zeta)


def test_finite_depth_boundary_conditions_and_symmetry():
    omega, h = 3.0, 1.5
    K = omega**2 / G_ACC
    xi = np.array([0.0, 0.0, -0.4])
    x = np.array([0.7, 0.2, -0.9])
    assert green.finite_depth_green(x, xi, h, omega) == pytest.approx(green.finite_depth_green(xi, x, h, omega), rel=1e-10)
    d = 1e-4
    top = [green.finite_depth_green(np.array([0.5, 0, -k * d]), xi, h, omega) for k in range(3)]
    dgdz = (3 * top[0] - 4 * top[1] + top[2]) / (2 * d)
    assert abs(K * top[0] - dgdz) < 1e-4 * abs(K * top[0])
    bot = [green.finite_depth_green(np.array([0.5, 0, -h + k * d]), xi, h, omega) for k in range(3)]
    dgdz = (-3 * bot[0] + 4 * bot[1] - bot[2]) / (2 * d)
    assert abs(dgdz) < 1e-4 * abs(bot[0])


def test_finite_depth_derivatives_match_differences():
    omega, h = 2.5, 2.0
    for R, z, zeta in [(0.3, -0.1, -0.2), (1.2, -0.8, -0.05)]:
        g, gr, gz = green.finite_wave(R, z, zeta, h, omega)
        d = 1e-5
        fr = (green.finite_wave(R + d, z, zeta, h, omega)[0] - green.finite_wave(R - d, z, zeta, h, omega)[0]) / (2 * d)
        fz = (green.finite_wave(R, z + d, zeta, h, omega)[0] - green.finite_wave(R, z - d, zeta, h, omega)[0]) / (2 * d)
        assert abs(gr - fr) < 1e-5 * (abs(fr) + abs(g))
        assert abs(gz - fz) < 1e-5 * (abs(fz) + abs(g))


def test_finite_depth_tends_to_deep_water():
    omega = 5.0  # K = 2.55 /m: K h = 38 at h = 15 m
    x, xi = np.array([0.8, 0.0, -0.2]), np.array([0.0, 0.1, -0.5])
    deep = green.deep_green(x, xi, omega)
    errs = [abs(green.finite_depth_green(x, xi, h, omega) - deep) / abs(deep) for h in (2.0, 5.0, 15.0)]
    assert errs[-1] < 1e-4
    assert errs[0] > errs[1] > errs[2]
