"""wectool.bem.solve against published data, analytic limits and the energy/reciprocity
relations of linear wave theory (never against itself only)."""

import math

import numpy as np
import pytest

import wectool
from wectool.bem import heave_resonance, solve
from wectool.bem.mesh import panel_mesh
from wectool.bem.solver import Problem
from wectool.domain.errors import SceneError
from wectool.domain.waves import group_velocity, wavenumber
from wectool.validation import cases, references

RHO, G = 1000.0, 9.81


def test_hemisphere_heave_against_hulme_1982():
    """Hulme (1982), J. Fluid Mech. 121: A and B of a floating hemisphere, K a = 0.1-2.5,
    within 2 %, and A(inf) = rho V / 2 (moderate mesh: 0.05 a panels, lid on); the case of
    the validation report."""
    comparison = cases.bem_hemisphere()
    assert not comparison.failures(), comparison.failures()


def cylinder_heave_eigen(a, T, h, omega, n=30, m=60):
    """Heave A33, B33 of a truncated vertical cylinder (radius a, draft T) in depth h by
    eigenfunction matching at r = a (Yeung 1981, Appl. Ocean Res. 3(3), 119-133: the same
    method, our own implementation; independent of the panel code). exp(+i w t)."""
    from scipy.optimize import brentq
    from scipy.special import hankel2, iv, kv

    K, d = omega**2 / G, h - T
    k = float(wavenumber(omega, h))
    km = [brentq(lambda x: x * np.tan(x * h) + K, (j - 0.5) * np.pi / h + 1e-12, j * np.pi / h - 1e-12)
          for j in range(1, m + 1)]
    lam = np.arange(n + 1) * np.pi / d
    x, w = np.polynomial.legendre.leggauss(200)
    u1, w1 = 0.5 * d * (x + 1), 0.5 * d * w  # u = z + h under the cylinder
    u2, w2 = 0.5 * h * (x + 1), 0.5 * h * w  # outside
    Z = [lambda u: np.cosh(k * u)] + [lambda u, q=q: np.cos(q * u) for q in km]
    dR2 = [-k * hankel2(1, k * a) / hankel2(0, k * a)] + [-q * kv(1, q * a) / kv(0, q * a) for q in km]
    dR1 = [0.0] + [q * iv(1, q * a) / iv(0, q * a) for q in lam[1:]]
    na, nb = n + 1, m + 1
    mat = np.zeros((na + nb, na + nb), complex)
    rhs = np.zeros(na + nb, complex)
    for i in range(na):  # continuity of phi under the cylinder, projected on cos(lam_i u)
        c = np.cos(lam[i] * u1)
        mat[i, i] = np.sum(w1 * c * c)
        mat[i, na:] = [-np.sum(w1 * Zj(u1) * c) for Zj in Z]
        rhs[i] = -np.sum(w1 * (u1**2 - a**2 / 2) / (2 * d) * c)  # particular solution
    for j in range(nb):  # radial velocity: 0 on the wall, continuous below, projected on Z_j
        mat[na + j, na + j] = dR2[j] * np.sum(w2 * Z[j](u2) ** 2)
        mat[na + j, :na] = [-dR1[i] * np.sum(w1 * np.cos(lam[i] * u1) * Z[j](u1)) for i in range(na)]
        rhs[na + j] = np.sum(w1 * (-a / (2 * d)) * Z[j](u1))
    A = np.linalg.solve(mat, rhs)[:na]
    # int phi n_z dS over the bottom (n_z = -1)
    I = (np.pi / d) * (d**2 * a**2 / 2 - a**4 / 8) + A[0] * np.pi * a**2
    I += sum(A[i] * (-1) ** i * 2 * np.pi * a * iv(1, lam[i] * a) / (lam[i] * iv(0, lam[i] * a)) for i in range(1, na))
    return RHO * I.real, -omega * RHO * I.imag


def test_truncated_cylinder_finite_depth_against_eigenfunction_solution():
    """a = 1 m, draft 0.5 m, depth 2 m (finite-depth Green function in the solver): A33 and
    B33 within 1.5 % of the converged eigenfunction-matching solution (its own truncation
    n = 30/60 is converged to 0.1 %)."""
    a, T, h = 1.0, 0.5, 2.0
    prof = np.array([(0, 0.2), (a, 0.2), (a, -T), (0.0, -T)])
    dev = wectool.Device(wectool.AxisymmetricHull(prof, name="cylinder"), mass=RHO * np.pi * a * a * T)
    om = np.array([0.5, 1.0, 2.0, 3.0])
    hd = solve(dev, om, depth=h, panel_size=0.1, headings=(), infinite_frequency=False)
    for w, A, B in zip(om, hd.added_mass[:, 0, 0], hd.radiation_damping[:, 0, 0]):
        A_ref, B_ref = cylinder_heave_eigen(a, T, h, w)
        assert A == pytest.approx(A_ref, rel=0.015)
        assert B == pytest.approx(B_ref, rel=0.015)


def test_truncated_cylinder_low_frequency_limits():
    """Deep water, long waves: excitation -> rho g A_wp (Froude-Krylov of a hydrostatic
    wave) and B33 -> rho w^3 A_wp^2 / (2 g) (energy relation with that excitation)."""
    prof = np.array([(0, 0.2), (1.0, 0.2), (1.0, -1.0), (0.0, -1.0)])
    dev = wectool.Device(wectool.AxisymmetricHull(prof, name="cylinder"), mass=RHO * np.pi)
    om = np.array([0.05, 0.1])
    hd = solve(dev, om, panel_size=0.1, infinite_frequency=False)
    awp = np.pi
    X = np.abs(hd.excitation_force[:, 0, 0])
    assert X[0] == pytest.approx(RHO * G * awp, rel=2e-3)
    B = hd.radiation_damping[:, 0, 0]
    assert B / (RHO * om**3 * awp**2 / (2 * G)) == pytest.approx([1, 1], rel=0.02)


@pytest.fixture(scope="module")
def wavebot_problem():
    dev = wectool.wavebot()
    mesh = panel_mesh(dev.hull, panel_size=0.05, lid_max_depth=0.05)
    return dev, Problem(mesh, ("heave",), dev.center_of_gravity, math.inf, dev.rho, dev.g)


@pytest.mark.parametrize("f_hz", [0.3, 0.6, 1.0])
def test_wavebot_energy_and_haskind_relations(wavebot_problem, f_hz):
    """B33 = k |X3|^2 / (4 rho g Cg) with the Haskind excitation (1 %), and Haskind
    excitation vs direct diffraction + Froude-Krylov (2 %). The energy identity holds for
    the discrete source method only as the mesh converges, hence the fine 0.05 m panels."""
    dev, prob = wavebot_problem
    w = 2 * np.pi * f_hz
    r = prob.frequency(w, [0.0], haskind=True)
    X_dir = (r["FK"] + r["DIF"])[0, 0]
    X_h = r["HASKIND"][0, 0]
    k, cg = wavenumber(w), group_velocity(w)
    assert r["B"][0, 0] == pytest.approx(k * abs(X_h) ** 2 / (4 * RHO * G * cg), rel=0.01)
    assert abs(X_h - X_dir) < 0.02 * abs(X_dir)


def test_surge_pitch_energy_relations_and_reciprocity():
    """Truncated cylinder (a = draft = 1 m), moments about (0, 0, -0.2): surge and pitch
    (modes m = +-1) obey B11 = k|X1|^2/(8 rho g Cg) and B55 likewise for an axisymmetric
    body (|X(beta)| ~ |cos beta|), Haskind = direct excitation, A15 = A51, B15 = B51."""
    prof = np.array([(0, 0.2), (1.0, 0.2), (1.0, -1.0), (0.0, -1.0)])
    dev = wectool.Device(wectool.AxisymmetricHull(prof, name="cylinder"), mass=RHO * np.pi,
                         dofs=("surge", "heave", "pitch"), center_of_gravity=(0, 0, -0.2))
    mesh = panel_mesh(dev.hull, panel_size=0.08, n_theta=128)
    prob = Problem(mesh, dev.dofs, dev.center_of_gravity, math.inf, RHO, G)
    w = math.sqrt(0.8 * G)
    r = prob.frequency(w, [0.0], haskind=True)
    k, cg = wavenumber(w), group_velocity(w)
    X_dir = (r["FK"] + r["DIF"])[0]
    for j in (0, 2):  # surge, pitch
        assert r["B"][j, j] == pytest.approx(k * abs(r["HASKIND"][0, j]) ** 2 / (8 * RHO * G * cg), rel=0.02)
        assert abs(r["HASKIND"][0, j] - X_dir[j]) < 0.03 * abs(X_dir[j])
    assert r["A"][0, 2] == pytest.approx(r["A"][2, 0], rel=0.01)
    assert r["B"][0, 2] == pytest.approx(r["B"][2, 0], rel=0.01)
    # heave decouples from surge and pitch for a body of revolution
    assert abs(r["A"][1, 0]) < 1e-6 * r["A"][1, 1] and abs(r["A"][1, 2]) < 1e-6 * r["A"][1, 1]
    # a wave along +y excites sway/roll, not surge/pitch
    r90 = prob.frequency(w, [np.pi / 2])
    assert abs((r90["FK"] + r90["DIF"])[0, 0]) < 1e-6 * abs(X_dir[0])


def test_symmetry_reduction_matches_full_matrix():
    """Block-circulant FFT reduction = the same panels solved as one dense system."""
    dev = wectool.wavebot()
    om = [2 * np.pi * 0.7]
    a = solve(dev, om, panel_size=0.2, n_theta=16)
    b = solve(dev, om, panel_size=0.2, n_theta=16, symmetry=False)
    assert a.mesh["sectors"] == 16 and b.mesh["sectors"] == 1
    assert a.added_mass[0, 0, 0] == pytest.approx(b.added_mass[0, 0, 0], rel=1e-9)
    assert a.radiation_damping[0, 0, 0] == pytest.approx(b.radiation_damping[0, 0, 0], rel=1e-9)
    assert a.excitation_force[0, 0, 0] == pytest.approx(b.excitation_force[0, 0, 0], rel=1e-9)


def _spikiness(hd):
    A = hd.added_mass[:, 0, 0]
    return np.max(np.abs(np.diff(A, 2)) / A[1:-1])


def test_lid_removes_irregular_frequencies_wavebot():
    """Without the lid the WaveBot shows irregular-frequency spikes near 0.9 and 1.8 Hz;
    with it the added mass is smooth (fast check over 0.5-2 Hz, coarse mesh)."""
    dev = wectool.wavebot()
    om = 2 * np.pi * np.arange(0.5, 2.0001, 0.025)
    with_lid = solve(dev, om, panel_size=0.1, infinite_frequency=False)
    no_lid = solve(dev, om, panel_size=0.1, lid=False, infinite_frequency=False)
    assert _spikiness(no_lid) > 0.05
    assert _spikiness(with_lid) < 0.01
    assert with_lid.radiation_damping.min() > -0.005 * with_lid.radiation_damping.max()


@pytest.mark.slow
def test_lid_no_spikes_wavebot_0p1_to_3hz():
    dev = wectool.wavebot()
    om = 2 * np.pi * np.arange(0.1, 3.0001, 0.025)
    hd = solve(dev, om, panel_size=0.05, infinite_frequency=False)
    assert _spikiness(hd) < 0.01
    assert hd.radiation_damping.min() > -0.005 * hd.radiation_damping.max()


@pytest.mark.parametrize("depth", [math.inf, 2.0, 1.5])
def test_wavebot_heave_resonance(depth):
    """The resonance (zero of Im Zi = w(M + A) - K/w, M = 858 kg) is the root of the reactance
    computed directly at the BEM's nodes, and sits at the study's reading (all methods)."""
    dev = wectool.wavebot()
    om = 2 * np.pi * np.linspace(0.5, 0.8, 7)
    hd = solve(dev, om, depth=depth, panel_size=0.1, infinite_frequency=False)
    f_r, _, _ = heave_resonance(hd, 858.0)
    a, _, _, k = hd.heave()
    react = om * (858.0 + a) - k / om
    i = int(np.argmax(react > 0))  # first node above resonance
    assert i > 0 and react[i - 1] < 0
    f_lin = (om[i - 1] - react[i - 1] * (om[i] - om[i - 1]) / (react[i] - react[i - 1])) / (2 * np.pi)
    assert f_r == pytest.approx(f_lin, rel=2e-3)  # spline root vs linear root between two nodes
    published = references.wavebot_study()["radiation_multisine_case063_mask2b"]["resonance_hz_all_methods"]
    assert f_r == pytest.approx(published, abs=0.03)


def test_finite_depth_solution_tends_to_deep():
    dev = wectool.wavebot()
    om = [2 * np.pi * 0.8]
    deep = solve(dev, om, panel_size=0.15, n_theta=24)
    fin = solve(dev, om, depth=15.0, panel_size=0.15, n_theta=24)
    assert fin.added_mass[0, 0, 0] == pytest.approx(deep.added_mass[0, 0, 0], rel=2e-3)
    assert fin.radiation_damping[0, 0, 0] == pytest.approx(deep.radiation_damping[0, 0, 0], rel=2e-3)
    assert abs(fin.excitation_force[0, 0, 0] - deep.excitation_force[0, 0, 0]) < 2e-3 * abs(deep.excitation_force[0, 0, 0])


def test_user_errors():
    dev = wectool.wavebot()
    with pytest.raises(SceneError, match="depth"):
        solve(dev, [1.0], depth=0.4)
    with pytest.raises(SceneError, match="omega"):
        solve(dev, [0.0, 1.0])
    with pytest.raises(SceneError, match="dofs"):
        solve(dev, [1.0], dofs=("bob",))
    with pytest.raises(SceneError, match="panel_size"):
        solve(dev, [1.0], panel_size=-1)


def test_hydrodata_roundtrip_and_bemio(tmp_path):
    dev = wectool.wavebot()
    hd = solve(dev, 2 * np.pi * np.array([0.4, 0.6]), panel_size=0.2, n_theta=16)
    back = wectool.HydroData.load(hd.save(tmp_path / "wb.h5"))
    assert np.allclose(back.added_mass, hd.added_mass) and np.allclose(back.excitation_force, hd.excitation_force)
    assert back.mesh["panels"] == hd.mesh["panels"] and back.provenance["code"] == "wectool.bem"
    import h5py

    with h5py.File(hd.to_bemio(tmp_path / "wb_bemio.h5"), "r") as f:
        am = f["body1/hydro_coeffs/added_mass/all"][()]
        assert am.shape == (6, 6, 2)
        assert am[2, 2, 0] == pytest.approx(hd.added_mass[0, 0, 0] / dev.rho)


def test_pitch_hydrostatic_stiffness_exact_for_a_cylinder():
    """K55 = rho g (pi a^4/4 + V (z_b - z_g)) about the centre of gravity; K33 = rho g A_wp."""
    from wectool.bem import hydrostatic_stiffness

    prof = np.array([(0, 0.2), (1.0, 0.2), (1.0, -1.0), (0.0, -1.0)])
    dev = wectool.Device(wectool.AxisymmetricHull(prof, name="cylinder"), mass=RHO * np.pi,
                         dofs=("surge", "heave", "pitch"), center_of_gravity=(0, 0, -0.2))
    K = hydrostatic_stiffness(dev, dev.dofs, panel_mesh(dev.hull, panel_size=0.1))
    assert K[1, 1] == pytest.approx(RHO * G * np.pi, rel=1e-12)
    assert K[2, 2] == pytest.approx(RHO * G * (np.pi / 4 + np.pi * (-0.5 + 0.2)), rel=1e-3)
    assert abs(K[1, 2]) < 1e-6 * K[1, 1] and K[0, 0] == 0


def test_cli_bem_writes_hydro_file(tmp_path, capsys):
    from wectool.cli import main

    scene = tmp_path / "s.toml"
    scene.write_text('[scene]\nname = "bemtest"\ntest = "forced_radiation"\nmethod = "bem"\n'
                     '[device]\npreset = "wavebot"\n[force]\nsignal = "monochromatic"\namplitude = 800.0\nfrequency = 0.6\n[tank]\ndepth = 2.0\n'
                     '[bem]\nf_min = 0.4\nf_max = 0.9\nn_freq = 11\npanel_size = 0.2\nlid = true\n')
    out = tmp_path / "out.h5"
    assert main(["bem", str(scene), "--out", str(out), "--bemio", str(tmp_path / "b.h5"), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "heave resonance" in text and "wrote" in text
    hd = wectool.HydroData.load(out)
    assert hd.depth == 2.0 and np.allclose(hd.omega, 2 * np.pi * np.linspace(0.4, 0.9, 11))
    import h5py

    with h5py.File(tmp_path / "b.h5", "r") as f:  # BEMIO: added mass / rho, heave = index 2
        assert np.allclose(f["body1/hydro_coeffs/added_mass/all"][()][2, 2], hd.added_mass[:, 0, 0] / hd.rho)
    assert main(["bem", str(tmp_path / "missing.toml")]) == 2


def test_all_six_dofs_of_a_body_of_revolution():
    """Sway/roll mirror surge/pitch (A22 = A11, B44 = B55, X2(90 deg) = X1(0 deg)); yaw has
    no hydrodynamic load on a body of revolution."""
    prof = np.array([(0, 0.2), (1.0, 0.2), (1.0, -1.0), (0.0, -1.0)])
    dofs = ("surge", "sway", "heave", "roll", "pitch", "yaw")
    dev = wectool.Device(wectool.AxisymmetricHull(prof, name="cylinder"), mass=RHO * np.pi, dofs=dofs,
                         center_of_gravity=(0, 0, -0.2))
    prob = Problem(panel_mesh(dev.hull, panel_size=0.15, n_theta=32), dofs, dev.center_of_gravity, math.inf, RHO, G)
    w = 2.5
    r0, r90 = prob.frequency(w, [0.0]), prob.frequency(w, [np.pi / 2])
    A, B = r0["A"], r0["B"]
    assert A[1, 1] == pytest.approx(A[0, 0], rel=1e-9) and B[3, 3] == pytest.approx(B[4, 4], rel=1e-9)
    assert A[1, 3] == pytest.approx(-A[0, 4], rel=1e-9)  # sway-roll = -(surge-pitch)
    X0, X90 = (r0["FK"] + r0["DIF"])[0], (r90["FK"] + r90["DIF"])[0]
    assert X90[1] == pytest.approx(X0[0], rel=1e-6) and X90[3] == pytest.approx(-X0[4], rel=1e-6)
    assert abs(A[5, 5]) < 1e-9 * A[0, 0] and abs(X0[5]) < 1e-9 * abs(X0[0])
