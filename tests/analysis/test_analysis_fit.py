"""Parameter identification (treadsim.analysis.fit) on the synthetic data set and by hand.

The true parameters come from the sidecars' [extra] tables (examples/data/README.md);
the closed form enters the model only through C = 2 k_b a^2 and mu, which the tests use.
"""

import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import least_squares

import treadsim
from treadsim import units as u
from treadsim.analysis import read_curve
from treadsim.analysis.fit import dumps_toml, fit_scenario
from treadsim.analysis.fit.model import curve_test
from treadsim.errors import ScenarioError, TreadsimError

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "examples" / "data"
SCEN = ROOT / "scenarios"


def _truth(curve):
    e = curve.extra
    return (u.to_si(e["kb"], u.STIFFNESS_PER_LENGTH), u.to_si(e["half_length"], u.LENGTH),
            float(e["mu"]), u.to_si(e["noise_force"], u.FORCE))


def _brush(alpha, kb, a, mu, fz):
    """Closed-form F_y by hand: mu F_z (1 - lambda^3), lambda = 1 - min(theta tan(alpha), 1)."""
    theta = 2 * kb * a**2 / (3 * mu * fz)
    lam = 1 - np.minimum(theta * np.tan(alpha), 1.0)
    return mu * fz * (1 - lam**3)


@pytest.fixture(scope="module")
def lat_a():
    return read_curve(DATA / "lat100_A_alpha.csv")


@pytest.fixture(scope="module")
def fit_kb_mu(lat_a):
    """Compound A's LAT100 curve: k_b and mu, a fixed at the base file's 3.7 mm."""
    return fit_scenario(SCEN / "lat100_compound_A.toml", lat_a, "alpha-sweep",
                        ["tread.kb", "friction.mu"])


# --------------------------------------------------------------------------- TOML writer


@pytest.mark.parametrize("path", sorted(SCEN.glob("*.toml")), ids=lambda p: p.stem)
def test_toml_writer_round_trips_every_shipped_scenario(path):
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    assert tomllib.loads(dumps_toml(data)) == data


def test_toml_writer_escapes_strings_and_writes_every_value_type():
    data = {"title": 'a "quoted" \\ back\tslash\n line \u00e9 \x01 \x7f',
            "n": 3, "x": 1e-05, "big": 1.5e300, "neg": -0.0, "yes": True, "no": False,
            "inf": math.inf, "list": ["1 mm", 2, 3.5], "empty": [],
            "inline": {"start": "0 deg", "stop": "5 deg", "num": 11},
            "table": {"k": "v", "inner": {"a": 1}, "deeper": {"t": {"b": [1, 2]}}},
            "arr": [{"name": "one", "prog": {"d": ["0 m", "1 m"]}}, {"name": "two"}],
            "odd key": 1}
    back = tomllib.loads(dumps_toml(data))
    assert back == data
    assert math.copysign(1.0, back["neg"]) == -1.0
    with pytest.raises(TypeError, match="cannot write"):
        dumps_toml({"when": None})


# --------------------------------------------------------------------------- closed form


def test_kb_and_a_are_not_separately_identifiable_but_C_and_mu_are_recovered(lat_a):
    kb, a, mu, _ = _truth(lat_a)
    fit = fit_scenario(SCEN / "lat100_compound_A.toml", lat_a, "alpha-sweep",
                       "tread.kb,contact.half_length,friction.mu")
    assert not fit.identifiable
    (deg,) = fit.degeneracies
    assert set(deg.params) == {"tread.kb", "contact.half_length"}
    assert "tread.kb * contact.half_length^2 is determined" in deg.message
    # F depends on log kb + 2 log a: the null direction is (2, -1, 0) / sqrt(5)
    assert abs(deg.direction @ np.array([2, -1, 0]) / math.sqrt(5)) == pytest.approx(1, abs=1e-6)
    i, j = fit.names.index("tread.kb"), fit.names.index("contact.half_length")
    assert abs(fit.correlation[i, j]) > 1 - 1e-6
    kbp = fit.param("tread.kb")
    assert kbp.stderr > kbp.value                       # meaningless alone
    (c,) = fit.derived
    assert c.load == 65.0
    assert abs(c.value - 2 * kb * a**2) < 3 * c.stderr  # C = 208.09 N/rad
    assert 0 < c.stderr < 0.01 * c.value
    m = fit.param("friction.mu")
    assert abs(m.value - mu) < 3 * m.stderr
    # kept as near the start (the base file's 7.6 N/mm^2, 3.7 mm) as the data allow:
    # the fitted C spread over log kb and log a in the ratio 1 : 2 of the null direction
    start_c = 2 * 7.6e6 * 0.0037**2
    assert kbp.si_value == pytest.approx(7.6e6 * (c.value / start_c) ** (1 / 5), rel=1e-6)
    assert any("not separately identifiable" in w for w in fit.warnings)


def test_kb_and_mu_with_a_fixed_are_recovered_within_3_sigma(lat_a, fit_kb_mu):
    kb, a, mu, noise = _truth(lat_a)
    assert a == 0.0037            # the base scenario's half length at 65 N is the truth
    fit = fit_kb_mu
    assert fit.identifiable and fit.success
    kbp, mup = fit.param("tread.kb"), fit.param("friction.mu")
    assert kbp.unit == "N/mm^2" and kbp.si_unit == "N/m^2"
    assert kbp.si_value == pytest.approx(kbp.value * 1e6, rel=1e-12)
    assert abs(kbp.si_value - kb) < 3 * kbp.si_stderr
    assert abs(mup.value - mu) < 3 * mup.stderr
    n = len(lat_a)
    assert fit.dof == n - 2
    assert fit.residual_sd == pytest.approx(noise, rel=4 / math.sqrt(2 * n))
    assert -1 < fit.correlation[0, 1] < 1


def test_values_and_uncertainties_equal_a_direct_least_squares_on_the_closed_form(lat_a, fit_kb_mu):
    a, fz = 0.0037, lat_a.load
    fit = fit_kb_mu

    def resid(p):
        return _brush(lat_a.slip, p[0] * 1e6, a, p[1], fz) - lat_a.force

    ref = least_squares(resid, [7.0, 1.0], xtol=1e-14, ftol=1e-14, gtol=1e-14)
    r = resid(ref.x)
    h = 1e-6
    jac = np.column_stack([(resid(ref.x + d) - resid(ref.x - d)) / (2 * h)
                           for d in np.eye(2) * h])
    cov = np.linalg.inv(jac.T @ jac) * (r @ r) / (r.size - 2)
    assert fit.param("tread.kb").value == pytest.approx(ref.x[0], rel=1e-6)
    assert fit.param("friction.mu").value == pytest.approx(ref.x[1], rel=1e-6)
    assert fit.param("tread.kb").stderr == pytest.approx(math.sqrt(cov[0, 0]), rel=1e-3)
    assert fit.param("friction.mu").stderr == pytest.approx(math.sqrt(cov[1, 1]), rel=1e-3)
    corr = cov[0, 1] / math.sqrt(cov[0, 0] * cov[1, 1])
    assert fit.correlation[0, 1] == pytest.approx(corr, abs=1e-3)
    assert fit.residual_rms == pytest.approx(math.sqrt(np.mean(r**2)), rel=1e-6)


def test_weights_scale_the_residuals_but_not_the_values_or_uncertainties(lat_a, fit_kb_mu):
    _, _, _, noise = _truth(lat_a)
    fit = fit_scenario(SCEN / "lat100_compound_A.toml", lat_a, "alpha-sweep",
                       ["tread.kb", "friction.mu"], sigma=noise)
    for p, q in zip(fit.params, fit_kb_mu.params, strict=True):
        assert p.value == pytest.approx(q.value, rel=1e-6)
        assert p.stderr == pytest.approx(q.stderr, rel=1e-4)
    assert fit.residual_sd == pytest.approx(fit_kb_mu.residual_sd / noise, rel=1e-6)
    assert fit.curves[0].sigma == noise
    with pytest.raises(ScenarioError, match="one value per curve"):
        fit_scenario(SCEN / "lat100_compound_A.toml", lat_a, "alpha-sweep", ["friction.mu"],
                     sigma=[1.0, 2.0])


def test_fitted_scenario_runs_as_is_and_reproduces_the_data_within_the_noise(lat_a, fit_kb_mu, tmp_path):
    _, _, _, noise = _truth(lat_a)
    fit = fit_kb_mu
    path = tmp_path / "fitted.toml"
    path.write_text(fit.scenario_text, encoding="utf-8")
    data = tomllib.loads(fit.scenario_text)
    assert data["scenario"]["solver"] == "closed-form"
    assert data["tread"]["kb"] == f"{fit.param('tread.kb').value:.6g} N/mm^2"
    assert data["friction"]["mu"] == float(f"{fit.param('friction.mu').value:.6g}")
    assert [t["name"] for t in data["test"]] == ["alpha-sweep", "load-sweep"]
    result = treadsim.solve(treadsim.load_scenario(path))
    assert result.success
    fy = result.test("alpha-sweep").fy            # 0..60 deg by 0.5 deg, as the data
    n = fy.size
    rms = math.sqrt(np.mean((lat_a.force - fy) ** 2))
    assert rms == pytest.approx(noise, rel=4 / math.sqrt(2 * n))
    # 6 significant digits: 5e-6 relative on kb and mu, forces <= mu F_z = 78 N
    np.testing.assert_allclose(fy, fit.curves[0].model, rtol=0, atol=1e-3)


def test_power_law_half_length_fits_its_reference(lat_a):
    _, a, _, _ = _truth(lat_a)
    fit = fit_scenario(SCEN / "lat100_compound_A.toml", lat_a, "alpha-sweep",
                       ["contact.half_length", "friction.mu"])
    p = fit.param("contact.half_length")
    assert p.key == "contact.half_length.reference" and p.unit == "mm"
    assert abs(p.si_value - a) < 3 * p.si_stderr
    hl = tomllib.loads(fit.scenario_text)["contact"]["half_length"]
    assert hl["reference"] == f"{p.value:.6g} mm" and hl["reference_load"] == "65 N"


def test_dynamic_half_length_fits_the_cornering_stiffness(lat_a):
    kb, a, mu, _ = _truth(lat_a)
    fit = fit_scenario(SCEN / "lat100_compound_A_dynamic.toml", lat_a, "alpha-sweep",
                       ["contact.half_length.cornering_stiffness", "friction.mu"])
    c = fit.param("contact.half_length.cornering_stiffness")
    assert c.unit == "N/rad" and fit.identifiable
    assert abs(c.value - 2 * kb * a**2) < 3 * c.stderr
    # the dynamic length makes 2 kb a^2 = C: the derived slip stiffness is the parameter
    assert fit.derived[0].value == pytest.approx(c.value, rel=1e-9)
    assert fit.derived[0].stderr == pytest.approx(c.stderr, rel=1e-3)
    scen = fit.scenario()
    kb_file = scen.tread.stiffness_per_length(scen.contact.half_width)
    assert scen.contact.half_length.at(65.0, kb_file) == pytest.approx(
        math.sqrt(float(f"{c.value:.6g}") / (2 * kb_file)), rel=1e-12)


def test_kb_has_no_effect_with_the_dynamic_length(lat_a):
    fit = fit_scenario(SCEN / "lat100_compound_A_dynamic.toml", lat_a, "alpha-sweep",
                       ["tread.kb", "contact.half_length.cornering_stiffness", "friction.mu"])
    (deg,) = fit.degeneracies
    assert deg.params == ("tread.kb",) and "no effect" in deg.message
    assert fit.param("tread.kb").value == pytest.approx(7.6, rel=1e-9)   # kept at its start
    assert math.isfinite(fit.param("friction.mu").stderr)


def test_tire_alpha_and_kappa_sweeps_fitted_together():
    ca, ck = read_curve(DATA / "tire_A_alpha.csv"), read_curve(DATA / "tire_A_kappa.csv")
    kb, a, mu, noise = _truth(ca)
    fit = fit_scenario(SCEN / "passenger_tire_flat.toml", [ca, ck],
                       ["alpha-sweep", "kappa-sweep"], ["tread.kb", "friction.mu"])
    assert [c.test for c in fit.curves] == ["alpha-sweep", "kappa-sweep"]
    kbp, mup = fit.param("tread.kb"), fit.param("friction.mu")
    assert abs(kbp.si_value - kb) < 3 * kbp.si_stderr
    assert abs(mup.value - mu) < 3 * mup.stderr
    for c in fit.curves:
        assert c.rms == pytest.approx(noise, rel=4 / math.sqrt(2 * c.slip.size))
        np.testing.assert_allclose(c.residuals, c.measured - c.model)
    # each curve is matched to the test that sweeps its slip
    with pytest.raises(ScenarioError, match="sweep slip_ratio"):
        fit_scenario(SCEN / "passenger_tire_flat.toml", [ck], ["alpha-sweep", "alpha-sweep"],
                     ["friction.mu"])


def _write_curve(folder, alpha_deg, force, load="130 N", speed="5 km/h", machine="flat"):
    lines = ["slip_angle [deg], Fy [N]"] + [f"{float(x)!r}, {float(f)!r}"
                                            for x, f in zip(alpha_deg, force, strict=True)]
    (folder / "c.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    (folder / "c.toml").write_text(f'compound = "X"\nload = "{load}"\nspeed = "{speed}"\n'
                                   f'machine = "{machine}"\n', encoding="utf-8")
    return read_curve(folder / "c.csv")


def test_the_curve_load_overrides_the_test_load_noise_free(tmp_path, fit_base_text):
    deg = np.arange(0.0, 31.0)           # uneven end: 31 points, written as a sweep table
    curve = _write_curve(tmp_path, deg, _brush(np.radians(deg), 7.6e6, 3.7e-3, 1.1, 130.0))
    (tmp_path / "base.toml").write_text(fit_base_text, encoding="utf-8")
    fit = fit_scenario(tmp_path / "base.toml", curve, "sweep", "tread.kb,friction.mu")
    assert fit.param("tread.kb").value == pytest.approx(7.6, rel=1e-7)
    assert fit.param("friction.mu").value == pytest.approx(1.1, rel=1e-7)
    assert fit.residual_rms < 1e-9
    # the evaluation test: the curve's load, speed and slip points
    test = curve_test(tomllib.loads(fit_base_text)["test"][0], curve, 0)
    assert test["load"] == "130.0 N" and u.to_si(test["speed"], u.SPEED) == pytest.approx(5 / 3.6)
    assert test["slip_angle"]["num"] == 31 and test["fields"] is False


def test_uneven_slip_points_are_written_as_a_list(tmp_path, fit_base_text):
    deg = np.array([0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 30.0])
    curve = _write_curve(tmp_path, deg, _brush(np.radians(deg), 7.6e6, 3.7e-3, 1.1, 130.0))
    test = curve_test(tomllib.loads(fit_base_text)["test"][0], curve, 0)
    assert [u.to_si(v, u.ANGLE) for v in test["slip_angle"]] == pytest.approx(np.radians(deg))
    (tmp_path / "base.toml").write_text(fit_base_text, encoding="utf-8")
    fit = fit_scenario(tmp_path / "base.toml", curve, "sweep", "tread.kb,friction.mu")
    assert fit.param("tread.kb").value == pytest.approx(7.6, rel=1e-7)
    assert fit.param("friction.mu").value == pytest.approx(1.1, rel=1e-7)


# --------------------------------------------------------------------------- bristle


def test_bristle_fit_on_a_tiny_grid_starts_from_the_closed_form_fit():
    full = read_curve(DATA / "tire_A_alpha.csv")
    kb, _, mu, _ = _truth(full)
    curve = dataclasses.replace(full, slip=full.slip[::4], force=full.force[::4], moment=None)
    fit = fit_scenario(SCEN / "passenger_tire_flat.toml", curve, "alpha-sweep",
                       ["tread.kb", "friction.mu"], method="bristle", grid=(30, 1),
                       threads=1)
    assert fit.method == "bristle" and fit.warm_start is not None
    assert fit.warm_start.method == "closed-form"
    for p, w in zip(fit.params, fit.warm_start.params, strict=True):
        assert p.initial == w.value
    kbp, mup = fit.param("tread.kb"), fit.param("friction.mu")
    assert abs(kbp.si_value - kb) < 3 * kbp.si_stderr
    assert abs(mup.value - mu) < 3 * mup.stderr
    # the fitted file keeps the scenario's own grid
    assert tomllib.loads(fit.scenario_text)["grid"] == {"nx": 200, "ny": 8}


def test_bristle_fit_of_exponential_friction_recovers_its_parameters(tmp_path, fit_base_text):
    text = fit_base_text.replace('solver = "closed-form"', 'solver = "bristle"').replace(
        "mu = 1.0", 'law = "exponential"\nmu_static = 1.1\nmu_kinetic = 0.8\nv_c = "0.5 m/s"'
    ).replace('kb = "5 N/mm^2"', 'kb = "7.6 N/mm^2"\nloss_factor = 0.3\nloss_frequency = '
              '"10 Hz"').replace('{ start = "0 deg", stop = "40 deg", num = 41 }',
                                 '{ start = "0 deg", stop = "40 deg", num = 9 }')
    text += "[grid]\nnx = 30\nny = 1\n"
    (tmp_path / "truth.toml").write_text(text, encoding="utf-8")
    truth = treadsim.solve(treadsim.load_scenario(tmp_path / "truth.toml"),
                           threads=1).test("sweep")
    curve = _write_curve(tmp_path, np.degrees(truth.slip_angle), truth.fy, load="65 N",
                         speed="10 km/h")
    start = text.replace("mu_static = 1.1", "mu_static = 1.0").replace(
        "mu_kinetic = 0.8", "mu_kinetic = 0.7").replace('v_c = "0.5 m/s"', 'v_c = "0.8 m/s"')
    (tmp_path / "start.toml").write_text(start, encoding="utf-8")
    fit = fit_scenario(tmp_path / "start.toml", curve, "sweep",
                       ["friction.mu_static", "friction.mu_kinetic", "friction.v_c"],
                       method="bristle", threads=1)
    assert fit.warm_start is None          # the closed form cannot honour this law
    assert fit.param("friction.mu_static").value == pytest.approx(1.1, rel=1e-6)
    assert fit.param("friction.mu_kinetic").value == pytest.approx(0.8, rel=1e-6)
    assert fit.param("friction.v_c").si_value == pytest.approx(0.5, rel=1e-6)
    assert fit.param("friction.v_c").unit == "m/s"


# --------------------------------------------------------------------------- errors


def test_errors_name_the_problem(lat_a, tmp_path, fit_base_text):
    base = SCEN / "lat100_compound_A.toml"
    with pytest.raises(ScenarioError, match="has no test 'nope'"):
        fit_scenario(base, lat_a, "nope", ["friction.mu"])
    with pytest.raises(ScenarioError, match=r"friction.mu_static is not in the base scenario.*mu"):
        fit_scenario(base, lat_a, "alpha-sweep", ["friction.mu_static"])
    with pytest.raises(ScenarioError, match="cornering_stiffness"):
        fit_scenario(SCEN / "lat100_compound_A_dynamic.toml", lat_a, "alpha-sweep",
                     ["contact.half_length"])
    with pytest.raises(ScenarioError, match="repeat"):
        fit_scenario(base, lat_a, "alpha-sweep", ["friction.mu", "friction.mu"])
    with pytest.raises(ScenarioError, match="'rectangle' in the base scenario is not a number"):
        fit_scenario(base, lat_a, "alpha-sweep", ["contact.shape"])
    with pytest.raises(ScenarioError, match="only a number or a quantity"):
        fit_scenario(base, lat_a, "alpha-sweep", ["test"])
    with pytest.raises(ScenarioError, match="method must be"):
        fit_scenario(base, lat_a, "alpha-sweep", ["friction.mu"], method="magic")
    with pytest.raises(ScenarioError, match="outside its bounds"):
        fit_scenario(base, lat_a, "alpha-sweep", ["friction.mu"], bounds={"friction.mu": (2, 3)})
    text = fit_base_text.replace("mu = 1.0", 'law = "exponential"\nmu_static = 1.1\n'
                                             'mu_kinetic = 0.8\nv_c = "0.5 m/s"')
    (tmp_path / "exp.toml").write_text(text.replace('solver = "closed-form"',
                                                    'solver = "bristle"'), encoding="utf-8")
    flat = _write_curve(tmp_path, np.degrees(lat_a.slip), lat_a.force)
    with pytest.raises(TreadsimError, match="cannot be honoured by solver 'closed-form'"):
        fit_scenario(tmp_path / "exp.toml", flat, "sweep", ["friction.mu_static"])


def test_fit_figure_shows_data_model_and_residuals(lat_a, fit_kb_mu):
    from treadsim.analysis.figures import fit_figure

    fit = fit_kb_mu
    fig = fit_figure(fit)
    top, bottom = fig.axes[:2]
    x, y = top.lines[0].get_data()
    np.testing.assert_allclose(x, np.degrees(lat_a.slip))
    np.testing.assert_allclose(y, lat_a.force)
    np.testing.assert_allclose(top.lines[1].get_ydata(), fit.curves[0].model)
    np.testing.assert_allclose(bottom.lines[0].get_ydata(), lat_a.force - fit.curves[0].model)


def test_curves_of_another_machine_or_slip_are_refused(tmp_path, fit_base_text):
    deg = np.arange(0.0, 31.0)
    force = _brush(np.radians(deg), 7.6e6, 3.7e-3, 1.1, 130.0)
    (tmp_path / "base.toml").write_text(fit_base_text, encoding="utf-8")      # machine.kind "flat"
    for spelling in ("LAT100", "lat100", "Grosch wheel"):
        curve = _write_curve(tmp_path, deg, force, machine=spelling)
        with pytest.raises(ScenarioError) as err:
            fit_scenario(tmp_path / "base.toml", curve, "sweep", "friction.mu")
        assert str(err.value) == (
            f"{tmp_path / 'c.toml'}: machine = {spelling!r} (machine.kind 'lat100') but the "
            f"scenario {tmp_path / 'base.toml'} has machine.kind 'flat': fit c.csv with a "
            "'lat100' scenario")
    # the other way round: tire data (machine = "tire", the flat road) on the LAT100
    kappa = read_curve(DATA / "tire_A_kappa.csv")
    with pytest.raises(ScenarioError, match=r"tire_A_kappa.toml: machine = 'tire' "
                                            r"\(machine.kind 'flat'\) but the scenario "
                                            r".*lat100_compound_A.toml has machine.kind "
                                            r"'lat100'"):
        fit_scenario(SCEN / "lat100_compound_A.toml", kappa, "alpha-sweep", "tread.kb")
    # a slip-ratio curve and a test that sweeps the slip angle
    with pytest.raises(ScenarioError, match=r"passenger_tire_flat.toml: test 'alpha-sweep' "
                                            r"sweeps slip_angle but tire_A_kappa.csv is a "
                                            r"slip_ratio curve"):
        fit_scenario(SCEN / "passenger_tire_flat.toml", kappa, "alpha-sweep", "tread.kb")


def test_an_unknown_machine_is_fitted_with_a_warning(tmp_path, fit_base_text):
    deg = np.arange(0.0, 31.0)
    curve = _write_curve(tmp_path, deg, _brush(np.radians(deg), 7.6e6, 3.7e-3, 1.1, 130.0),
                         machine="MTS Flat-Trac")
    (tmp_path / "base.toml").write_text(fit_base_text, encoding="utf-8")
    fit = fit_scenario(tmp_path / "base.toml", curve, "sweep", "tread.kb,friction.mu")
    assert fit.param("friction.mu").value == pytest.approx(1.1, rel=1e-7)
    assert ("c.toml: machine 'MTS Flat-Trac' is not a known machine ('LAT100' or 'tire', "
            "see treadsim.analysis.measured); not checked against the scenario's "
            "machine.kind 'flat'") in fit.warnings


def test_the_fitted_scenario_has_its_own_name(fit_kb_mu):
    data = tomllib.loads(fit_kb_mu.scenario_text)
    assert data["scenario"]["name"] == "lat100-compound-A-fitted"
    assert fit_kb_mu.scenario().name == "lat100-compound-A-fitted"


def test_the_si_unit_of_a_fitted_length_is_written_as_a_symbol():
    """``(0.1061 +- 0.0096 meter)`` beside the other values' ``m`` (new-user trial)."""
    import tomllib
    from pathlib import Path

    from treadsim.analysis.fit.parameters import parameter_spec

    text = (Path(__file__).resolve().parents[2] / "scenarios" / "lat100_compound_A.toml"
            ).read_text(encoding="utf-8")
    spec = parameter_spec(tomllib.loads(text), "machine.track_radius", None, None, True)
    assert (spec.unit, spec.si_unit, spec.si_per_unit) == ("mm", "m", pytest.approx(1e-3))
    # treadsim's SI units of the dimension, not pint's base units (kg/s^2 for N/m; review)
    data = {"carcass": {"lateral_stiffness": "190 N/mm", "yaw_stiffness": "20.8 N*m/rad"},
            "thermal": {"conductivity": "0.25 W/(m*K)"}}
    for key, si in (("carcass.lateral_stiffness", "N/m"), ("carcass.yaw_stiffness", "N*m/rad"),
                    ("thermal.conductivity", "W/(m*K)")):
        assert parameter_spec(data, key, None, None, True).si_unit == si
