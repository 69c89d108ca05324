"""Scenario files: loading, defaults, validation messages, --set overrides, resolved writer."""

import math
import tomllib

import pytest
from _riverice_toy import NO_REGISTRIES
from hypothesis import given
from hypothesis import strategies as st

from riverice.registry import Registry
from riverice.scenario import (
    SCHEMA,
    ScenarioError,
    ScenarioFileNotFoundError,
    builtin_names,
    defaults,
    from_dict,
    load_scenario,
    parse_override,
    validate,
)
from riverice.scenario.toml_writer import dumps, format_value


def load(raw, overrides=(), **kw):
    return from_dict(raw, overrides, registries=NO_REGISTRIES, **kw)


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_builtin_scenarios_exist_and_are_valid():
    names = builtin_names()
    assert {"default", "fig3", "fig4"} <= set(names)
    for name in names:
        s = load_scenario(name, registries=NO_REGISTRIES)
        assert s.name == name
        assert s.source == f"builtin:{name}"


def test_fig3_and_fig4_are_the_papers_cases():
    fig3 = load_scenario("fig3", registries=NO_REGISTRIES)
    fig4 = load_scenario("fig4", registries=NO_REGISTRIES)
    assert fig3["geometry"]["length"] == 5000.0 and fig3["geometry"]["width"] == 500.0
    assert fig3["geometry"]["booms"] == [[[4500.0, 0.0], [4500.0, 500.0]]]
    assert fig3["hydraulics"]["current_u"] == 0.6
    assert fig3["ice"]["thickness"] == 0.2 and fig3["ice"]["concentration"] == 0.6
    assert fig3["ice"]["drag_coefficient"] == 0.02
    # 900 parcels of 50 m x 50 m between the upstream end and the boom
    x0, x1 = fig3["ice"]["extent"]
    assert (x1 - x0) / 50.0 * (500.0 / 50.0) == 900
    assert fig3["ice"]["bank_friction"] == 0.0
    assert fig4["ice"]["bank_friction"] == 1.04
    # the same physical set-up (the numerical options of the two cases may differ)
    fig4.data["ice"]["bank_friction"] = 0.0
    for section in ("geometry", "hydraulics", "ice"):
        assert fig4.data[section] == fig3.data[section], section
    # the fig3 scenario runs as the verification case does (docs: theory, pitfall 7)
    assert fig3["options"]["kernel"] == {"truncation": 3.0}
    assert fig3["time"]["courant"] == 0.3


def test_empty_scenario_gets_every_default():
    s = load({})
    for section, keys in SCHEMA.items():
        for key, spec in keys.items():
            if spec.default is not None:
                assert s[section][key] == spec.default
    assert s["geometry"]["left_bank"] is None and s["time"]["max_dt"] is None
    # derived keys are filled in
    assert s["ice"]["extent"] == [0.0, 4500.0]
    assert s["geometry"]["outflow_x"] == 5000.0


def test_resolved_scenario_round_trips(tmp_path):
    s = load_scenario("fig4", ["ice.thickness=0.3", "options.law.e=2.0"], registries=NO_REGISTRIES)
    path = s.write(tmp_path / "scenario.toml")
    again = load_scenario(str(path), registries=NO_REGISTRIES)
    assert again.data == s.data
    assert tomllib.loads(path.read_text())["ice"]["thickness"] == 0.3


def test_malformed_toml_names_file_and_line(tmp_path):
    path = write(tmp_path, "[ice]\nthickness = 0.2\nconcentration = = 0.6\n")
    with pytest.raises(ScenarioError, match=r"not valid TOML.*line 3"):
        load_scenario(str(path), registries=NO_REGISTRIES)


def test_unknown_key_suggests_the_closest():
    with pytest.raises(ScenarioError, match=r"ice\.thicknes.*Did you mean 'thickness'") as e:
        load({"ice": {"thicknes": 0.3}})
    assert e.value.key == "ice.thicknes"


def test_key_in_the_wrong_section_suggests_its_section():
    with pytest.raises(ScenarioError, match=r"Did you mean 'ice.parcel_size'"):
        load({"geometry": {"parcel_size": 10.0}})


def test_unknown_section_suggests_the_closest():
    with pytest.raises(ScenarioError, match=r"unknown section \[ise\].*Did you mean 'ice'"):
        load({"ise": {"thickness": 0.3}})


@pytest.mark.parametrize(
    "section, key, value, pattern",
    [
        (
            "ice",
            "thickness",
            -0.2,
            r"ice\.thickness = -0\.2 is out of range; allowed: a number in \(0\.0, inf\)",
        ),
        ("ice", "concentration", 1.5, r"ice\.concentration = 1\.5 .*\(0\.0, 1\.0\]"),
        ("ice", "friction_angle", 90.0, r"ice\.friction_angle = 90\.0 .*\(0\.0, 90\.0\)"),
        ("time", "end", 0, r"time\.end = 0 is out of range"),
        ("time", "max_steps", -1, r"time\.max_steps = -1 .*an integer in \[0, inf\)"),
        ("ice", "thickness", "thick", r"ice\.thickness = 'thick' has the wrong type \(str\)"),
        ("ice", "thickness", True, r"ice\.thickness = True has the wrong type"),
        ("time", "max_steps", 2.5, r"time\.max_steps = 2\.5 has the wrong type"),
        ("output", "vtk", 1, r"output\.vtk = 1 has the wrong type .*true or false"),
        ("ice", "thickness", math.nan, r"ice\.thickness = nan is not finite"),
        ("geometry", "booms", [[[1.0, 2.0]]], r"geometry\.booms\[0\] .*at least two"),
        ("ice", "extent", [5.0, 1.0], r"ice\.extent .*a < b"),
    ],
)
def test_wrong_type_or_range_names_key_value_and_allowed(section, key, value, pattern):
    with pytest.raises(ScenarioError, match=pattern):
        load({section: {key: value}})


def test_boom_outside_the_channel_is_refused():
    with pytest.raises(ScenarioError, match=r"geometry\.booms\[0\] point \[6000\.0, 0\.0\]"):
        load({"geometry": {"booms": [[[6000.0, 0.0], [6000.0, 500.0]]]}})


def test_one_bank_without_the_other_is_refused():
    with pytest.raises(ScenarioError, match="left_bank is set but not its partner"):
        load({"geometry": {"left_bank": [[0.0, 100.0], [1000.0, 100.0]]}})


class _Gauss:
    def __init__(self, support: float = 3.0) -> None:
        self.support = support


def _registries():
    kernels = Registry("kernel")
    kernels.register("gaussian")(_Gauss)
    kernels.register("wendland-c2")(_Gauss.__class__("W", (_Gauss,), {}))
    return {**NO_REGISTRIES, "kernel": kernels}


def test_method_names_are_checked_against_the_registry():
    expected = (
        r"methods\.kernel: unknown kernel 'gausian'; "
        r"known: gaussian, wendland-c2\. Did you mean 'gaussian'"
    )
    with pytest.raises(ScenarioError, match=expected):
        from_dict({"methods": {"kernel": "gausian"}}, registries=_registries())
    s = from_dict({"methods": {"kernel": "Gaussian"}}, registries=_registries())
    assert s["methods"]["kernel"] == "gaussian"


def test_method_options_are_checked_against_the_constructor():
    s = from_dict({"options": {"kernel": {"support": 2.0}}}, registries=_registries())
    assert s["options"]["kernel"] == {"support": 2.0}
    with pytest.raises(
        ScenarioError,
        match=r"options\.kernel\.suport.*takes support.*"
        r"Did you mean 'support'",
    ):
        from_dict({"options": {"kernel": {"suport": 2.0}}}, registries=_registries())
    with pytest.raises(ScenarioError, match=r"options\.kernal.*Did you mean 'kernel'"):
        from_dict({"options": {"kernal": {}}}, registries=_registries())


def test_missing_bathymetry_file(tmp_path):
    path = write(tmp_path, '[hydraulics]\nbathymetry = "reach.xyz"\n')
    with pytest.raises(
        ScenarioFileNotFoundError,
        match=r"hydraulics\.bathymetry = 'reach\.xyz'"
        r": file not found",
    ) as e:
        load_scenario(str(path), registries=NO_REGISTRIES)
    assert isinstance(e.value, FileNotFoundError)
    assert str(tmp_path / "reach.xyz") in str(e.value)
    (tmp_path / "reach.xyz").write_text("0 0 0\n")
    with pytest.warns(UserWarning, match=r"bathymetry = 'reach.xyz' has no effect with "
                                         r"methods.hydrodynamics = 'uniform'"):
        s = load_scenario(str(path), registries=NO_REGISTRIES)
    assert s["hydraulics"]["bathymetry"] == str((tmp_path / "reach.xyz").resolve())


def test_missing_scenario_file_and_unknown_builtin(tmp_path):
    with pytest.raises(ScenarioFileNotFoundError, match="does not exist"):
        load_scenario(str(tmp_path / "nope.toml"), registries=NO_REGISTRIES)
    with pytest.raises(ScenarioFileNotFoundError, match=r"Did you mean 'fig3'.*default, fig3"):
        load_scenario("fig33", registries=NO_REGISTRIES)


def test_set_overrides():
    s = load(
        {},
        [
            "ice.thickness=0.3",
            "methods.kernel=wendland-c2",
            "output.vtk=true",
            "geometry.booms=[[[100, 0], [100, 500]]]",
            "scenario.name=my run",
        ],
    )
    assert s["ice"]["thickness"] == 0.3
    assert s["methods"]["kernel"] == "wendland-c2"
    assert s["output"]["vtk"] is True
    assert s["geometry"]["booms"] == [[[100.0, 0.0], [100.0, 500.0]]]
    assert s["scenario"]["name"] == "my run"
    assert s.overrides[0] == "ice.thickness=0.3"


def test_bad_overrides():
    with pytest.raises(ScenarioError, match="expected KEY=VALUE"):
        parse_override("ice.thickness")
    with pytest.raises(ScenarioError, match="section.key"):
        parse_override("thickness=0.3")
    with pytest.raises(ScenarioError, match="Did you mean 'thickness'"):
        load({}, ["ice.thicknes=0.3"])
    with pytest.raises(ScenarioError, match="out of range"):
        load({}, ["ice.thickness=-1"])


def test_validate_does_not_modify_its_input():
    raw = {"ice": {"thickness": 1}}
    out = validate(raw, registries=NO_REGISTRIES)
    assert raw == {"ice": {"thickness": 1}}
    assert out["ice"]["thickness"] == 1.0 and isinstance(out["ice"]["thickness"], float)


def test_defaults_are_fresh_copies():
    d = defaults()
    d["geometry"]["booms"][0][0][0] = -1.0
    assert defaults()["geometry"]["booms"][0][0][0] == 4500.0


scalars = st.one_of(
    st.booleans(),
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=False),
    st.text(max_size=20),
)
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4), max_leaves=8)
keys = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), min_size=1, max_size=8)


@given(st.dictionaries(keys, st.dictionaries(keys, values, max_size=4), max_size=3))
def test_toml_writer_round_trips(document):
    assert tomllib.loads(dumps(document)) == document


def test_format_value_special_floats():
    assert format_value(float("inf")) == "inf"
    assert format_value(-float("inf")) == "-inf"
    assert math.isnan(tomllib.loads(f"v = {format_value(float('nan'))}")["v"])


def test_the_fig4_scenario_steps_exactly_as_the_verification_case():
    """``riverice run fig4`` is the verified configuration: the same numbers, step by step."""
    import numpy as np

    from riverice.scenario.build import build_simulation
    from verification import fig4_bank_friction as f4

    scenario = build_simulation(load_scenario("fig4"))
    box = []
    f4.simulate_bank_jam(**dict(f4.PAPER, **f4.CASE_METHOD), max_steps=0,
                         on_simulation=box.append)
    case = box[0]
    assert scenario.parcels.n == case.parcels.n == 900
    np.testing.assert_array_equal(scenario.parcels.position, case.parcels.position)
    assert scenario.law.stoppage == "pariset-hausser" and scenario.boundary.stick_slip
    for _ in range(3):
        scenario.step()
        case.step()
        assert scenario.time == case.time
        np.testing.assert_array_equal(scenario.parcels.velocity, case.parcels.velocity)


def test_outflow_x_moves_the_section_where_parcels_leave():
    """geometry.outflow_x is where ice leaves (it used to set only the default extent)."""
    import numpy as np

    from riverice.scenario.build import build_simulation

    sets = ["geometry.booms=[]", "geometry.outflow_x=400", "ice.extent=[250, 400]",
            "hydraulics.current_u=2.0"]
    sim = build_simulation(load_scenario("default", sets))
    np.testing.assert_allclose(sim.channel.outflow.vertices[:, 0], 400.0)
    np.testing.assert_allclose(np.sort(sim.channel.outflow.vertices[:, 1]), [0.0, 60.0])
    before = sim.parcels.n
    sim.run(120.0)
    assert sim.state.mass_out > 0 and sim.parcels.n < before
    assert (sim.parcels.position[:, 0] <= 400.0 + 1e-9).all()  # nothing lingers past it
    # the default stays at the banks' downstream end
    plain = build_simulation(load_scenario("default"))
    np.testing.assert_allclose(plain.channel.outflow.vertices[:, 0], 600.0)


@pytest.mark.parametrize("sets, key, words", [
    (["geometry.outflow_x=700", "geometry.booms=[]", "ice.extent=[0, 300]"],
     "geometry.outflow_x", "outside the channel"),
    (["geometry.outflow_x=300", "ice.extent=[0, 350]", "geometry.booms=[]"],
     "ice.extent", "past geometry.outflow_x"),
    (["geometry.outflow_x=300"], "geometry.booms", "downstream of geometry.outflow_x"),
    (["ice.extent=[-50, 100]"], "ice.extent", "starts upstream of the channel"),
])
def test_outflow_x_errors_name_the_key(sets, key, words):
    from riverice.scenario.build import build_simulation

    with pytest.raises(ScenarioError, match=words) as exc:
        build_simulation(load_scenario("default", sets))
    assert exc.value.key == key
    assert key in str(exc.value)


@pytest.mark.parametrize("sets, outflow", [
    # a bend whose outer bank bulges past its end (x = 1300 m against the end's 1200 m)
    (["geometry.left_bank=[[0,200],[900,200],[1000,400],[1000,800]]",
      "geometry.right_bank=[[0,0],[1100,0],[1300,300],[1200,800]]",
      "geometry.booms=[]", "ice.extent=[100,600]"], [[1000.0, 800.0], [1200.0, 800.0]]),
    # a reach that runs towards -x, with a boom "downstream" at x = 300 m
    (["geometry.left_bank=[[1000,0],[0,0]]", "geometry.right_bank=[[1000,200],[0,200]]",
      "geometry.booms=[[[300,0],[300,200]]]", "ice.extent=[500,900]",
      "hydraulics.current_u=-0.5"], [[0.0, 0.0], [0.0, 200.0]]),
])
def test_custom_banks_keep_their_own_outflow_section_without_outflow_x(sets, outflow, tmp_path):
    """outflow_x unset: the section stays across the banks' last points (it used to be
    moved to the banks' largest x, refusing the bend and putting the -x reach's outflow on
    its inflow line)."""
    import numpy as np

    from riverice.scenario.build import build_simulation

    scenario = load_scenario("default", sets)
    sim = build_simulation(scenario)
    np.testing.assert_allclose(sim.channel.outflow.vertices, outflow)
    assert sim.parcels.n > 0
    # the resolved file re-runs as it stands (it used to record outflow_x as if set)
    again = load_scenario(str(scenario.write(tmp_path / "scenario.toml")))
    assert again.data == scenario.data
    np.testing.assert_allclose(build_simulation(again).channel.outflow.vertices, outflow)


def test_a_bank_crossing_the_outflow_line_twice_is_refused():
    from riverice.geometry.channel import Channel

    left = [(0, 100), (200, 100), (150, 150), (300, 150)]  # doubles back over x = 175
    right = [(0, 0), (300, 0)]
    ch = Channel(left, right)
    with pytest.raises(ValueError, match=r"left_bank crosses x = 175.0 m 3 times"):
        ch.set_outflow_at(175.0)
    with pytest.raises(ValueError, match=r"outflow x = 400.0 m is outside the channel"):
        ch.set_outflow_at(400.0)
    ch.set_outflow_at(250.0)
    assert ch.outflow.vertices.tolist() == [[250.0, 150.0], [250.0, 0.0]]


@pytest.mark.parametrize("setting, key", [
    ("options.law.max_concentration=0.9", "options.law.max_concentration"),
    ("options.law.rho_ice=900", "options.law.rho_ice"),
])
def test_a_shared_material_constant_is_set_once_in_ice(setting, key):
    from riverice.scenario.build import build_simulation

    with pytest.raises(ScenarioError, match=r"differs from ice\.") as exc:
        build_simulation(load_scenario("default", [setting]))
    assert exc.value.key == key


def test_initial_and_inflow_concentrations_above_n_max_name_their_key():
    with pytest.raises(ScenarioError, match=r"ice.concentration = 0.9 is above") as exc:
        load({"ice": {"concentration": 0.9}})
    assert exc.value.key == "ice.concentration"
    with pytest.raises(ScenarioError, match=r"ice.inflow_concentration = 0.9") as exc:
        load({"ice": {"inflow_concentration": 0.9, "inflow_discharge": 1.0}})
    assert exc.value.key == "ice.inflow_concentration"
    # unused values are not judged: no inflow, or no initial cover
    load({"ice": {"inflow_concentration": 0.9}})
    load({"ice": {"concentration": 0.9, "initial_cover": False}})


def test_a_relative_path_on_the_command_line_is_relative_to_the_current_directory(
        tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ScenarioFileNotFoundError) as exc:
        load_scenario("default", ["hydraulics.bathymetry=nofile.csv"], registries=NO_REGISTRIES)
    assert str(tmp_path / "nofile.csv") in str(exc.value)  # not the built-in scenario folder


@pytest.mark.parametrize("setting, where", [
    ("options.simulation.rho_ice=900", "ice.density"),
    ("options.simulation.parcels=1", r"the \[ice\] section \(initial cover\)"),
    ("options.simulation.kernel='gaussian'", "methods.kernel"),
    ("options.hydrodynamics.velocity=[2.0, 0.0]",
     "hydraulics.current_u and hydraulics.current_v"),
])
def test_simulation_options_set_by_other_keys_point_there(setting, where):
    with pytest.raises(ScenarioError, match=rf"is set by {where}; set it there") as exc:
        load_scenario("default", [setting])
    assert exc.value.key == setting.split("=")[0]
    with pytest.raises(ScenarioError) as exc:
        load_scenario("default", ["options.simulation.foo=1"])
    listed = str(exc.value)
    assert "damping_time" in listed and "parcels" not in listed and "kernel" not in listed


def test_a_set_override_takes_the_sweeps_aliases():
    scenario = load_scenario("default", ["flow.discharge=600", "bed.manning=0.04",
                                         "methods.hydrodynamics=finite-element"])
    assert scenario["hydraulics"]["discharge"] == 600.0
    assert scenario["hydraulics"]["manning_bed"] == 0.04


@pytest.mark.parametrize("override, words", [
    ("options.law.delta_min=true", "options.law.delta_min = true is a boolean; allowed: a "
                                   "number, as its default 0.0001 (ViscousPlasticLaw)"),
    ("options.law.friction_angle_deg=30", "options.law.friction_angle_deg is set by "
                                          "ice.friction_angle"),
    ("options.integrator.courant=1.0", "options.integrator.courant is set by time.courant"),
    ("options.boundary.friction_coefficient=0.5", "is set by ice.bank_friction"),
])
def test_options_that_are_booleans_or_set_elsewhere_are_refused(override, words):
    with pytest.raises(ScenarioError) as caught:
        load_scenario("default", [override])
    assert words in str(caught.value)


def test_a_method_swapped_under_another_methods_options_says_how_to_empty_them():
    with pytest.raises(ScenarioError, match=r"takes no options\. \(a table written for another "
                                            r"method is emptied with --set 'options.kernel=\{\}'"):
        load_scenario("fig3", ["methods.kernel=cubic_spline"])
    scenario = load_scenario("fig3", ["methods.kernel=cubic_spline", "options.kernel={}"])
    assert scenario["options"]["kernel"] == {}


def test_boom_bins_narrower_than_the_parcels_are_warned_about():
    with pytest.warns(UserWarning, match=r"geometry.boom_bins = 10 cuts boom 0 \(60 m\) into "
                                         r"bins of 6 m, narrower than ice.parcel_size = 10.0 m"):
        load_scenario("default", ["geometry.boom_bins=10"])
