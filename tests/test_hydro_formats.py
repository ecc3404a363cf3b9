"""Coefficients in and out: the Capytaine/WecOptTool NetCDF layout, WAMIT and NEMOH files,
and a scene's [bem] file, checked against analytic forces and hand-written files."""

import dataclasses
import math
import warnings

import numpy as np
import pytest
import xarray as xr
from scipy.special import j1

from wectool.cli import main
from wectool.domain.errors import SceneError
from wectool.domain.hydro import HydroData
from wectool.domain.hydrofiles import harmonic_grid

RHO, G = 1025.0, 9.80665
R, T = 0.5, 0.4  # vertical truncated cylinder: radius, draft [m]
OMEGA = np.array([0.8, 1.5, 2.5])  # deep water, k = omega^2 / g


def fk_wectool(omega):
    """Froude-Krylov (surge, heave) force per unit wave amplitude on the cylinder, in
    wectool's exp(+i omega t) convention. The incident wave eta = a cos(omega t - k x) has
    the complex amplitude a exp(-i k x) and the pressure p = rho g a exp(k z) exp(-i k x).
    Heave: F3 = integral of p over the bottom (z = -T) = rho g a exp(-k T) pi R^2 2 J1(kR)/(kR),
    real and positive (-> rho g A_wp exp(-k T) for kR -> 0: the crest is over the body at
    t = 0). Surge: F1 = -integral of p n_x over the wall = -rho g a R (1 - exp(-kT))/k *
    integral of exp(-i k R cos th) cos th d th = +2 pi i rho g a R J1(kR) (1 - exp(-kT))/k:
    phase +90 deg (the surge force leads the elevation at x = 0 by a quarter period)."""
    k = omega**2 / G
    f3 = RHO * G * math.pi * R**2 * np.exp(-k * T) * 2 * j1(k * R) / (k * R)
    f1 = 2j * math.pi * RHO * G * R * j1(k * R) * (1 - np.exp(-k * T)) / k
    return np.stack([f1, f3], axis=-1)[:, None, :]


def fk_capytaine(omega):
    """The same forces derived in Capytaine's exp(-i omega t) convention: eta = a cos(k x -
    omega t) = Re(a exp(i k x) exp(-i omega t)), p = rho g a exp(k z) exp(+i k x), so the
    heave force is unchanged (real, positive) and the surge integral gives -2 pi i J1(kR):
    F1 = -2 pi i rho g a R J1(kR) (1 - exp(-kT))/k, phase -90 deg."""
    k = omega**2 / G
    f3 = RHO * G * math.pi * R**2 * np.exp(-k * T) * 2 * j1(k * R) / (k * R)
    f1 = -2j * math.pi * RHO * G * R * j1(k * R) * (1 - np.exp(-k * T)) / k
    return np.stack([f1, f3], axis=-1)[:, None, :]


def cylinder_hydro(depth=math.inf):
    """Surge-heave coefficients: analytic Froude-Krylov forces, a made-up diffraction part,
    and radiation matrices whose off-diagonal entries differ slightly (to see transposes)."""
    nw = len(OMEGA)
    a = np.array([[300.0, 12.0], [12.2, 450.0]]) * (1 + 0.1 * np.arange(nw))[:, None, None]
    b = np.array([[80.0, 3.0], [3.02, 150.0]]) * (1 + 0.2 * np.arange(nw))[:, None, None]
    fk = fk_wectool(OMEGA)
    dif = fk * (0.2 - 0.3j)
    return HydroData(omega=OMEGA, dofs=("surge", "heave"), headings=[0.0], added_mass=a, radiation_damping=b,
                     excitation_force=fk + dif, froude_krylov_force=fk, diffraction_force=dif,
                     hydrostatic_stiffness=np.diag([0.0, RHO * G * math.pi * R**2]),
                     added_mass_inf=np.array([[250.0, 10.0], [10.0, 400.0]]), depth=depth, rho=RHO, g=G)


def complex_var(ds, name):
    """A complex variable of a NetCDF dataset read with xarray alone."""
    da = ds[name]
    assert da.dims[0] == "complex"
    return da.sel(complex="re").values + 1j * da.sel(complex="im").values


def test_netcdf_layout_read_by_xarray_alone(tmp_path):
    hd = cylinder_hydro()
    path = hd.to_netcdf(tmp_path / "cyl.nc", mass=321.0, body_name="cylinder")
    with xr.open_dataset(path) as ds:
        ds.load()
    rad, exc, mat = ("omega", "radiating_dof", "influenced_dof"), ("omega", "wave_direction", "influenced_dof"), \
        ("influenced_dof", "radiating_dof")
    assert set(ds.data_vars) == {"added_mass", "radiation_damping", "Froude_Krylov_force", "diffraction_force",
                                 "excitation_force", "hydrostatic_stiffness", "inertia_matrix", "added_mass_inf"}
    assert ds["added_mass"].dims == rad and ds["radiation_damping"].dims == rad
    for name in ("Froude_Krylov_force", "diffraction_force", "excitation_force"):
        assert ds[name].dims == ("complex",) + exc
    assert ds["hydrostatic_stiffness"].dims == mat and ds["inertia_matrix"].dims == mat
    assert list(ds["complex"].values) == ["re", "im"]
    assert list(ds["radiating_dof"].values) == ["Surge", "Heave"] == list(ds["influenced_dof"].values)
    np.testing.assert_allclose(ds["omega"].values, OMEGA, rtol=0, atol=0)
    np.testing.assert_allclose(ds["freq"].values, OMEGA / (2 * np.pi), rtol=1e-15)
    np.testing.assert_allclose(ds["period"].values, 2 * np.pi / OMEGA, rtol=1e-15)
    assert ds["freq"].dims == ("omega",) and ds["period"].dims == ("omega",)
    assert ds["wave_direction"].values.tolist() == [0.0]
    assert float(ds["rho"]) == RHO and float(ds["g"]) == G and math.isinf(float(ds["water_depth"]))
    assert str(ds["body_name"].values) == "cylinder"
    assert "exp(-i omega t)" in ds.attrs["time_convention"]
    # radiation: A[i, j] is the force on i per acceleration of j, stored at (radiating j, influenced i)
    assert float(ds["added_mass"].sel(omega=OMEGA[0], radiating_dof="Heave", influenced_dof="Surge")) == 12.0
    assert float(ds["radiation_damping"].sel(omega=OMEGA[0], radiating_dof="Surge", influenced_dof="Heave")) == 3.02
    np.testing.assert_array_equal(ds["inertia_matrix"].values, 321.0 * np.eye(2))
    np.testing.assert_array_equal(ds["hydrostatic_stiffness"].values, hd.hydrostatic_stiffness)
    # phases against the independent exp(-i omega t) derivation
    fk = complex_var(ds, "Froude_Krylov_force")
    np.testing.assert_allclose(fk, fk_capytaine(OMEGA), rtol=1e-12)
    np.testing.assert_allclose(np.angle(fk[:, 0, 0]), -np.pi / 2, atol=1e-12)
    assert np.all(fk[:, 0, 1].real > 0) and np.allclose(fk[:, 0, 1].imag, 0)
    kr = OMEGA[0] ** 2 / G * R  # small-body limit at the lowest frequency: 2 J1(kR)/(kR) -> 1
    assert abs(fk[0, 0, 1] / (RHO * G * math.pi * R**2 * math.exp(-OMEGA[0] ** 2 / G * T)) - 1) < kr**2 / 8 * 1.01
    dif = complex_var(ds, "diffraction_force")
    np.testing.assert_allclose(dif, fk_capytaine(OMEGA) * (0.2 + 0.3j), rtol=1e-12)
    np.testing.assert_allclose(complex_var(ds, "excitation_force"), fk + dif, rtol=1e-12)


def test_netcdf_round_trip_is_exact(tmp_path):
    hd = cylinder_hydro(depth=3.0)
    back = HydroData.read_netcdf(hd.to_netcdf(tmp_path / "cyl.nc"))
    assert back.dofs == hd.dofs and back.depth == 3.0 and back.rho == RHO and back.g == G
    for name in ("omega", "headings", "added_mass", "radiation_damping", "excitation_force", "froude_krylov_force",
                 "diffraction_force", "hydrostatic_stiffness", "added_mass_inf"):
        np.testing.assert_array_equal(getattr(back, name), getattr(hd, name), err_msg=name)


def test_mass_number_refused_with_rotations():
    hd = cylinder_hydro()
    hd6 = HydroData(omega=hd.omega, dofs=("heave", "pitch"), headings=hd.headings, added_mass=hd.added_mass,
                    radiation_damping=hd.radiation_damping, excitation_force=hd.excitation_force,
                    froude_krylov_force=hd.froude_krylov_force, diffraction_force=hd.diffraction_force,
                    hydrostatic_stiffness=hd.hydrostatic_stiffness)
    with pytest.raises(SceneError, match="inertia of \\['pitch'\\]"):
        hd6.to_xarray(mass=100.0)


def capytaine_style_file(path, a_inf=200.0):
    """A heave-only dataset as Capytaine writes it: omega including inf (the
    infinite-frequency added mass), no excitation_force (its parts only), dims in
    Capytaine's order, complex split over a leading `complex` dimension."""
    w = np.array([1.0, 2.0, np.inf])
    fk = np.array([3000.0 + 100j, 2500.0 - 200j, 0.0])[:, None, None]
    dif = np.array([-50.0 + 400j, 80.0 + 300j, 0.0])[:, None, None]
    ds = xr.Dataset(
        {"added_mass": (("omega", "radiating_dof", "influenced_dof"), np.array([300.0, 250.0, a_inf])[:, None, None]),
         "radiation_damping": (("omega", "radiating_dof", "influenced_dof"), np.array([90.0, 60.0, 0.0])[:, None, None]),
         "Froude_Krylov_force": (("complex", "omega", "wave_direction", "influenced_dof"), np.stack([fk.real, fk.imag])),
         "diffraction_force": (("complex", "omega", "wave_direction", "influenced_dof"), np.stack([dif.real, dif.imag])),
         "hydrostatic_stiffness": (("influenced_dof", "radiating_dof"), [[7000.0]])},
        coords={"omega": w, "wave_direction": [0.0], "radiating_dof": ["Heave"], "influenced_dof": ["Heave"],
                "complex": ["re", "im"], "rho": RHO, "g": G, "water_depth": np.inf, "body_name": "buoy"})
    ds.to_netcdf(path, engine="h5netcdf")
    return fk[:2], dif[:2]


def test_capytaine_layout_file_read(tmp_path):
    fk, dif = capytaine_style_file(tmp_path / "capy.nc")
    hd = HydroData.read(tmp_path / "capy.nc", rho=RHO, g=G, depth=math.inf)
    np.testing.assert_array_equal(hd.omega, [1.0, 2.0])
    np.testing.assert_array_equal(hd.added_mass[:, 0, 0], [300.0, 250.0])
    assert hd.added_mass_inf[0, 0] == 200.0
    np.testing.assert_array_equal(hd.froude_krylov_force, np.conj(fk))  # exp(-i w t) -> exp(+i w t)
    np.testing.assert_array_equal(hd.excitation_force, np.conj(fk + dif))
    with pytest.raises(SceneError, match="depth = inf; the scene has depth = 5"):
        HydroData.read(tmp_path / "capy.nc", rho=RHO, g=G, depth=5.0)


# --- WAMIT -----------------------------------------------------------------------------
# The powers of ULEN, written out per DOF pair from WAMIT's manual (section 4): added mass
# and damping L^3 (both forces), L^4 (force-moment), L^5 (both moments); hydrostatics one
# less; exciting forces L^2, moments L^3.
RAD_POWER = {(1, 1): 3, (1, 3): 3, (3, 1): 3, (3, 3): 3, (1, 5): 4, (5, 1): 4, (3, 5): 4, (5, 3): 4, (5, 5): 5}
EXC_POWER = {1: 2, 3: 2, 5: 3}


def wamit_case(tmp_path, ulen=2.0, negative_b=False):
    """Dimensional surge-heave-pitch coefficients and the .1/.3/.hst files that hold them."""
    periods = np.array([8.0, 4.0, 2.0])
    omega = 2 * np.pi / periods
    wamit = [1, 3, 5]
    rng = np.random.default_rng(7)
    base = rng.uniform(50, 500, (3, 3))
    A = np.array([(base + base.T) * (1 + 0.1 * k) for k in range(3)])
    Bb = rng.uniform(1, 40, (3, 3))
    B = np.array([(Bb + Bb.T) * (1 + 0.3 * k) for k in range(3)])
    if negative_b:
        B[2, 1, 1] = -5.0
    a_inf = base + base.T
    X = rng.uniform(100, 900, (3, 2, 3)) * np.exp(1j * rng.uniform(-np.pi, np.pi, (3, 2, 3)))
    C = np.array([[0.0, 0.0, 0.0], [0.0, 7000.0, -150.0], [0.0, -150.0, 900.0]])
    lines1 = []
    for i, wi in enumerate(wamit):
        for j, wj in enumerate(wamit):
            s = RHO * ulen ** RAD_POWER[wi, wj]
            lines1.append(f"{-1.0:.6E} {wi} {wj} {A[0, i, j] / s * 1.3:.9E}")  # zero frequency: ignored
            lines1.append(f"{0.0:.6E} {wi} {wj} {a_inf[i, j] / s:.9E}")
            for k, per in enumerate(periods):
                lines1.append(f"{per:.6E} {wi} {wj} {A[k, i, j] / s:.12E} {B[k, i, j] / (s * omega[k]):.12E}")
    lines3 = []
    for k, per in enumerate(periods):
        for h, beta in enumerate([0.0, 45.0]):
            for i, wi in enumerate(wamit):
                xbar = X[k, h, i] / (RHO * G * ulen ** EXC_POWER[wi])
                lines3.append(f"{per:.6E} {beta:.6E} {wi} {abs(xbar):.12E} {np.degrees(np.angle(xbar)):.12E} "
                              f"{xbar.real:.12E} {xbar.imag:.12E}")
    lines_h = [f"{wi} {wj} {C[i, j] / (RHO * G * ulen ** (RAD_POWER[wi, wj] - 1)):.12E}"
               for i, wi in enumerate(wamit) for j, wj in enumerate(wamit)]
    for suffix, lines in ((".1", lines1), (".3", lines3), (".hst", lines_h)):
        (tmp_path / f"body{suffix}").write_text("\n".join(lines) + "\n")
    return dict(omega=omega, A=A, B=B, a_inf=a_inf, X=X, C=C)


def test_wamit_reader_undoes_the_scaling(tmp_path):
    ref = wamit_case(tmp_path, ulen=2.0)
    hd = HydroData.read_wamit(tmp_path / "body.1", rho=RHO, g=G, ulen=2.0)
    assert hd.dofs == ("surge", "heave", "pitch")
    np.testing.assert_allclose(hd.omega, np.sort(ref["omega"]), rtol=1e-6)  # periods written to 7 digits
    order = np.argsort(ref["omega"])
    np.testing.assert_allclose(hd.added_mass, ref["A"][order], rtol=1e-10)
    np.testing.assert_allclose(hd.radiation_damping, ref["B"][order], rtol=1e-6)
    np.testing.assert_allclose(hd.added_mass_inf, ref["a_inf"], rtol=1e-9)
    np.testing.assert_allclose(hd.excitation_force, ref["X"][order], rtol=1e-10)  # WAMIT is exp(+i w t) too
    np.testing.assert_allclose(hd.headings, np.radians([0.0, 45.0]))
    np.testing.assert_allclose(hd.hydrostatic_stiffness, ref["C"], rtol=1e-10, atol=1e-9)
    heave = HydroData.read_wamit(tmp_path / "body", rho=RHO, g=G, ulen=2.0, dofs=("heave",))
    np.testing.assert_allclose(heave.radiation_damping[:, 0, 0], ref["B"][order][:, 1, 1], rtol=1e-6)


def test_wamit_negative_damping_warns_with_frequency(tmp_path):
    wamit_case(tmp_path, ulen=1.0, negative_b=True)
    with pytest.warns(UserWarning, match=r"negative heave radiation damping at 0\.5 Hz"):
        HydroData.read_wamit(tmp_path / "body.1", rho=RHO, g=G)


def test_wamit_nonfinite_and_missing_refused(tmp_path):
    wamit_case(tmp_path)
    text = (tmp_path / "body.3").read_text().splitlines()
    (tmp_path / "body.3").write_text("\n".join(text[:-1]) + "\n")
    with pytest.raises(SceneError, match="excitation is missing"):
        HydroData.read_wamit(tmp_path / "body.1", rho=RHO, g=G, ulen=2.0)
    (tmp_path / "body.3").write_text("\n".join(text[:-1] + [text[-1].replace(text[-1].split()[3], "NaN")]) + "\n")
    with pytest.raises(SceneError, match="non-finite"):
        HydroData.read_wamit(tmp_path / "body.1", rho=RHO, g=G, ulen=2.0)


# --- NEMOH -----------------------------------------------------------------------------
def nemoh_case(folder, asymmetric=False):
    """A NEMOH working folder for 6 DOFs, 3 frequencies, 2 headings; returns the values."""
    omega = np.array([0.5, 1.0, 1.5])
    rng = np.random.default_rng(3)
    base = rng.uniform(1, 100, (6, 6))
    A = np.array([(base + base.T) * (1 + 0.2 * k) for k in range(3)])
    B = np.array([(base + base.T) * 0.1 * (1 + k) for k in range(3)])
    if asymmetric:
        A[1, 2, 4] *= 1.5
    mag = rng.uniform(10, 1000, (3, 2, 6))
    phase = rng.uniform(-np.pi, np.pi, (3, 2, 6))  # NEMOH's phases: exp(-i w t)
    (folder / "Results").mkdir(parents=True)
    (folder / "Mesh").mkdir()
    lines = ['VARIABLES="w (rad/s)"'] + [f'"A{i}{j}" "B{i}{j}"' for i in range(1, 7) for j in range(1, 7)]
    for r in range(6):  # one zone per radiating (motion) DOF: A(force j, motion r)
        lines.append(f'Zone t="Motion of body 1 in DoF {r + 1}",I=  3,F=POINT')
        for k, w in enumerate(omega):
            lines.append(f"{w:.6E} " + " ".join(f"{A[k, j, r]:.12E} {B[k, j, r]:.12E}" for j in range(6)))
    (folder / "Results" / "RadiationCoefficients.tec").write_text("\n".join(lines) + "\n")
    lines = ['VARIABLES="w (rad/s)"'] + [f'"abs(F 1 {j})" "angle(F 1 {j})"' for j in range(1, 7)]
    for h, beta in enumerate([0.0, 90.0]):
        lines.append(f'Zone t="Diffraction force - beta =   {beta:.4f} deg",I=  3,F=POINT')
        for k, w in enumerate(omega):
            lines.append(f"{w:.6E} " + " ".join(f"{mag[k, h, j]:.12E} {phase[k, h, j]:.12E}" for j in range(6)))
    (folder / "Results" / "ExcitationForce.tec").write_text("\n".join(lines) + "\n")
    K = np.zeros((6, 6))
    K[2, 2], K[3, 3], K[4, 4] = 7000.0, 300.0, 300.0
    np.savetxt(folder / "Mesh" / "KH.dat", K)
    return dict(omega=omega, A=A, B=B, X=mag * np.exp(1j * phase), K=K)


def test_nemoh_reader(tmp_path):
    ref = nemoh_case(tmp_path / "nemoh")
    hd = HydroData.read_nemoh(tmp_path / "nemoh", rho=RHO, g=G, depth=10.0)
    assert hd.dofs == ("surge", "sway", "heave", "roll", "pitch", "yaw") and hd.depth == 10.0
    np.testing.assert_allclose(hd.added_mass, ref["A"], rtol=1e-11)
    np.testing.assert_allclose(hd.radiation_damping, ref["B"], rtol=1e-11)
    np.testing.assert_allclose(hd.excitation_force, np.conj(ref["X"]), rtol=1e-11)  # exp(-i w t) -> exp(+i w t)
    np.testing.assert_allclose(hd.headings, np.radians([0.0, 90.0]))
    np.testing.assert_array_equal(hd.hydrostatic_stiffness, ref["K"])
    heave = HydroData.read(tmp_path / "nemoh", rho=RHO, g=G, depth=10.0).select_dofs(("heave",))
    np.testing.assert_allclose(heave.added_mass[:, 0, 0], ref["A"][:, 2, 2], rtol=1e-11)


def test_nemoh_asymmetric_added_mass_warns(tmp_path):
    nemoh_case(tmp_path / "nemoh", asymmetric=True)
    with pytest.warns(UserWarning, match=r"added_mass is not symmetric at 0\.1592 Hz"):
        HydroData.read_nemoh(tmp_path / "nemoh", rho=RHO, g=G)


# --- a scene's own coefficients ---------------------------------------------------------
SCENE = """
[scene]
test = "moving_body_waves"
method = "frequency"
[device]
preset = "wavebot"
[waves]
type = "regular"
height = 0.1
period = 2.5
[pto]
k_pto = 100.0
b_pto = 100.0
[bem]
{bem}
"""


def constant_heave(b33=400.0, x3=5000.0 - 2000j):
    """Heave coefficients constant in frequency, so the optimum is known exactly."""
    w = np.linspace(1.0, 4.0, 7)
    n = len(w)
    x = np.full((n, 1, 1), x3)
    return HydroData(omega=w, dofs=("heave",), headings=[0.0], added_mass=np.full((n, 1, 1), 600.0),
                     radiation_damping=np.full((n, 1, 1), b33), excitation_force=x, froude_krylov_force=0.75 * x,
                     diffraction_force=0.25 * x, hydrostatic_stiffness=[[7000.0]], rho=1000.0, g=9.81)


def test_scene_bem_file_drives_the_fast_model(tmp_path):
    from wectool.cache import scene_hydro
    from wectool.fast.frequency import FrequencyModel
    from wectool.scene import load_scene

    hd = constant_heave()
    hd.to_netcdf(tmp_path / "mine.nc")
    (tmp_path / "s.toml").write_text(SCENE.format(bem='file = "mine.nc"'))
    scene = load_scene(tmp_path / "s.toml")
    assert scene.bem.file == tmp_path / "mine.nc"
    assert (scene.bem.f_min, scene.bem.n_freq) == (1.0 / (2 * np.pi), 7)
    model = FrequencyModel(scene.device, scene_hydro(scene))
    k, b, p = model.optimal_gains(0.1, 2.5)
    # unconstrained optimum: |X a|^2 / (8 B), a = H/2
    assert p == pytest.approx(abs(5000.0 - 2000j) ** 2 * 0.05**2 / (8 * 400.0), rel=1e-9)


@pytest.mark.parametrize("bem, message", [
    ('file = "none.nc"', "bem.file: .*none.nc: coefficient file not found"),
    ('file = "mine.nc"\npanel_size = 0.1', "bem.panel_size: does not go with bem.file"),
    ('file = "mine.txt"', "unknown kind of coefficient file"),
    ('file = "bad.1"', "bem.file: .*bad.1:1: expected numbers"),
])
def test_scene_bem_file_refused(tmp_path, bem, message):
    from wectool.scene import load_scene

    constant_heave().to_netcdf(tmp_path / "mine.nc")
    (tmp_path / "mine.txt").write_text("1 2 3\n")
    for s in (".1", ".3", ".hst"):
        (tmp_path / f"bad{s}").write_text("1.0 3 3 abc\n")
    (tmp_path / "s.toml").write_text(SCENE.format(bem=bem))
    with pytest.raises(SceneError, match=message):
        load_scene(tmp_path / "s.toml")


def test_scene_bem_file_missing_dof(tmp_path):
    from wectool.scene import load_scene

    hd = cylinder_hydro()
    dataclasses.replace(hd.select_dofs(("surge",)), rho=1000.0, g=9.81).to_netcdf(tmp_path / "surge.nc")
    (tmp_path / "s.toml").write_text(SCENE.format(bem='file = "surge.nc"'))
    with pytest.raises(SceneError, match=r"bem.file: .* has DOFs \['surge'\]; the device needs \['heave'\]"):
        load_scene(tmp_path / "s.toml")


def test_total_excitation_only_is_written_alone_with_a_warning():
    hd = cylinder_hydro()
    total = HydroData(omega=hd.omega, dofs=hd.dofs, headings=hd.headings, added_mass=hd.added_mass,
                      radiation_damping=hd.radiation_damping, excitation_force=hd.excitation_force,
                      hydrostatic_stiffness=hd.hydrostatic_stiffness)
    with pytest.warns(UserWarning, match="WEC.from_bem needs both"):
        ds = total.to_xarray()
    assert "excitation_force" in ds and "Froude_Krylov_force" not in ds and "diffraction_force" not in ds


def test_harmonic_grid():
    w = harmonic_grid(0.3, 10)
    np.testing.assert_allclose(w / (2 * np.pi), 0.3 * np.arange(1, 11), rtol=1e-15)
    with pytest.raises(SceneError):
        harmonic_grid(0.0, 3)


def test_cli_bem_converts_a_file_scene_to_netcdf(tmp_path, capsys):
    constant_heave().save(tmp_path / "mine.h5")
    (tmp_path / "s.toml").write_text(SCENE.format(bem='file = "mine.h5"'))
    assert main(["bem", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o"),
                 "--netcdf", str(tmp_path / "o.nc"), "--quiet"]) == 0
    with xr.open_dataset(tmp_path / "o.nc") as ds:
        ds.load()
    assert float(ds["inertia_matrix"].values[0, 0]) == 858.0  # the WaveBot's mass
    np.testing.assert_array_equal(complex_var(ds, "excitation_force")[:, 0, 0], 5000.0 + 2000j)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["bem", str(tmp_path / "s.toml"), "--harmonics", "0.3", "4", "--quiet"]) == 2
    assert "--harmonics" in capsys.readouterr().err


def test_scene_bem_file_at_another_depth_refused_for_the_sph_tank(tmp_path):
    from wectool.cache import scene_hydro
    from wectool.scene import load_scene

    constant_heave().to_netcdf(tmp_path / "mine.nc")
    (tmp_path / "s.toml").write_text(SCENE.format(bem='file = "mine.nc"'))
    scene = load_scene(tmp_path / "s.toml")
    with pytest.raises(SceneError, match="coefficients are for water depth inf m; this step needs them at 1.5 m"):
        scene_hydro(scene, depth=1.5)


def test_cli_bem_on_wecopttool_grid(tmp_path):
    """wectool bem --harmonics F1 N --netcdf: WecOptTool's grid (omega = 2 pi f1 (1..N), evenly
    spaced, no zero) and the scene's inertia in the file; radiation damping >= 0."""
    (tmp_path / "s.toml").write_text(SCENE.format(bem="panel_size = 0.1").replace("[bem]", "[tank]\ndepth = 2.0\n[bem]"))
    assert main(["bem", str(tmp_path / "s.toml"), "--out", str(tmp_path / "h.h5"), "--harmonics", "0.3", "2",
                 "--netcdf", str(tmp_path / "w.nc"), "--quiet"]) == 0
    with xr.open_dataset(tmp_path / "w.nc") as ds:
        ds.load()
    np.testing.assert_allclose(ds["freq"].values, [0.3, 0.6], rtol=1e-15)
    assert float(ds["water_depth"]) == 2.0 and float(ds["inertia_matrix"].values[0, 0]) == 858.0
    assert np.all(ds["radiation_damping"].values > 0)
    assert main(["bem", str(tmp_path / "s.toml"), "--harmonics", "0.3", "2.5", "--quiet"]) == 2


def test_study_refuses_a_bem_file(tmp_path):
    from wectool.runners.study import run_study

    constant_heave().to_netcdf(tmp_path / "mine.nc")
    (tmp_path / "s.toml").write_text(SCENE.format(bem='file = "mine.nc"'))
    with pytest.raises(SceneError, match="bem.file: the study runs its own BEM"):
        run_study(tmp_path / "s.toml", out=tmp_path / "o")
