"""Sweep specs: every key and value validated before any work, with errors that name them."""

from __future__ import annotations

import time
from importlib.resources import files

import numpy as np
import pytest

from tdcflc.errors import FileFormatError, LookupNameError, ParameterError, TdcflcError
from tdcflc.study import experiments as ex
from tdcflc.study import tuning
from tdcflc.sweep import runs as R
from tdcflc.sweep.spec import DEFAULT_MAX_RUNS, parse_spec, spec_from_dict

BASE = {"preset": "paper-ankle", "controllers": ["tdc"], "seeds": [0]}


def spec(**kw):
    return spec_from_dict({**BASE, **kw})


def test_a_grid_runs_every_cell_for_every_controller_and_seed_once():
    s = spec(
        controllers=["tdc", "tdc-ivf"],
        settings=["mbar-model"],
        seeds=[0, 1],
        grid={"controller.kp": [50, 100.0], "correction": {"ivf_gain": [10.0, 100.0, 1000.0]}},
    )
    assert s.n_cells == 6 and s.n_runs == 6 * 2 * 2
    runs = s.expand()
    # plain TDC ignores the IVF gain: it runs once per (kp, seed), not once per gain
    by_ctrl = {c: [r for r in runs if r.controller == c] for c in ("tdc", "tdc-ivf")}
    assert len(by_ctrl["tdc"]) == 2 * 2 and len(by_ctrl["tdc-ivf"]) == 6 * 2
    assert len({r.key for r in runs}) == len(runs)
    assert all(dict(r.values)["correction.ivf_gain"] is None for r in by_ctrl["tdc"])
    assert {dict(r.values)["controller.kp"] for r in runs} == {50.0, 100.0}


def test_settings_all_takes_each_presets_own_settings():
    s = spec_from_dict(
        {"presets": ["paper-ankle", "whole-body"], "controllers": ["tdc"], "seeds": [0, 1]}
    )
    presets = [ex.get_preset(p) for p in ("paper-ankle", "whole-body")]
    n_settings = sum(1 for p in presets for st in p.settings if st.reproduce)
    assert s.n_runs == n_settings * 2 == len(s.expand())
    # a setting reproduce does not run (the benchmark's 6 N m limit) only when named
    assert "mbar-model-limit6" not in {r.setting for r in s.expand()}
    named = spec_from_dict(
        {
            "presets": ["paper-ankle"],
            "settings": ["mbar-model-limit6"],
            "controllers": ["tdc"],
            "seeds": [0],
        }
    )
    assert [r.setting for r in named.expand()] == ["mbar-model-limit6"]


def test_the_key_is_the_configuration_not_its_spelling():
    default = spec().expand()[0]
    explicit = spec(grid={"controller.kp": 100}).expand()[0]  # the preset's own K_P
    as_float = spec(points=[{"controller.kp": 100.0}]).expand()[0]
    assert default.key == explicit.key == as_float.key
    assert spec(seeds=[1]).expand()[0].key != default.key
    assert spec(grid={"controller.kp": 101.0}).expand()[0].key != default.key
    assert spec(settings=["mbar-paper"]).expand()[0].key != default.key
    # the quick variant of paper-ankle is the whole trajectory: the same runs, the same keys
    assert spec(quick=True).expand()[0].key == default.key
    wb = spec_from_dict({**BASE, "preset": "whole-body"})
    assert (
        wb.expand()[0].key
        != spec_from_dict({**BASE, "preset": "whole-body", "quick": True}).expand()[0].key
    )


def test_unknown_keys_are_named_with_the_valid_ones():
    with pytest.raises(
        LookupNameError, match=r"key 'controler' is unknown \(did you mean 'controllers'"
    ):
        spec_from_dict({**BASE, "controler": ["tdc"]})
    with pytest.raises(LookupNameError) as e:
        spec(grid={"controller.kpp": [1.0]})
    assert "controller.kp" in str(e.value) and "correction.gain" in str(e.value)
    with pytest.raises(LookupNameError, match=r"'mbar-model'"):
        spec(settings=["mbar-modle"])
    with pytest.raises(LookupNameError, match=r"'tdc-flc'"):
        spec(controllers=["tdc-fcl"])
    with pytest.raises(LookupNameError, match=r"parameter 'sim.duration'"):
        spec(points=[{"sim.duration": 1.0}])


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ({"seeds": "0-9"}, r"seeds must be a non-empty array .* got string '0-9'"),
        ({"seeds": [0, -1]}, r"seeds\[1\] must be an integer >= 0, got int -1"),
        ({"seeds": {"start": 0}}, r"seeds as a table needs exactly"),
        ({"controllers": [1]}, r"controllers\[0\] must be a string, got int 1"),
        ({"quick": "yes"}, r"quick must be true or false, got string 'yes'"),
        (
            {"grid": {"controller.kp": "fast"}},
            r"grid.'controller.kp' must be a finite number, got string",
        ),
        (
            {"grid": {"controller.kp": [1.0, "x"]}},
            r"grid.'controller.kp'\[1\] must be a finite number",
        ),
        (
            {"grid": {"controller.reset_s_on_support_change": 1}},
            r"must be true or false, got int 1",
        ),
        ({"grid": [1, 2]}, r"grid must be a table"),
        ({"points": {"controller.kp": 1.0}}, r"points must be an array of tables"),
        ({"max_runs": 0}, r"max_runs must be between 1 and 100,000,000, got 0"),
        ({"random": {"count": 3, "seed": 1, "controller.kp": [1, 2]}}, r"a table with one of"),
    ],
)
def test_wrong_types_are_named_with_what_is_valid(bad, message):
    with pytest.raises(ParameterError, match=message):
        spec(**bad)


@pytest.mark.parametrize(
    "bad",
    [
        {"grid": {"controller.kp": []}},
        {"controllers": []},
        {"seeds": []},
        {"grid": {"controller.kp": {"from": 5.0, "to": 1.0, "step": 1.0}}},
        {"seeds": {"start": 0, "count": 0}},
    ],
)
def test_empty_grids_are_refused(bad):
    with pytest.raises(ParameterError, match=r"empty|non-empty|>= 1"):
        spec(**bad)


def test_a_billion_cell_grid_is_refused_with_its_count_before_any_expansion():
    names = [p for p in R.PARAMETER_NAMES if R.PARAMETERS[p].kind is float][:9]
    grid = {n: [float(i + 1) for i in range(10)] for n in names}
    t0 = time.perf_counter()
    with pytest.raises(ParameterError) as e:
        spec(grid=grid, seeds=[0, 1, 2], settings=["mbar-model"])
    msg = str(e.value)
    assert "3,000,000,000 runs" in msg and "1,000,000,000 cells" in msg
    assert f"max_runs = {DEFAULT_MAX_RUNS:,}" in msg
    assert time.perf_counter() - t0 < 60  # refused from the count: expanding would never end


def test_values_out_of_range_are_refused_at_expansion_before_any_run():
    with pytest.raises(ParameterError, match=r"tsm_power must be in"):
        spec(controllers=["tdc-tsm"], grid={"correction.tsm_power": [0.5, 1.5]}).expand()
    with pytest.raises(ParameterError, match=r"controller.kp must be finite and > 0"):
        spec(grid={"controller.kp": [-1.0]}).expand()
    with pytest.raises(ParameterError, match=r"coulomb_nm must be finite and >= 0"):
        spec(points=[{"disturbance.coulomb_nm": -3.0}]).expand()
    with pytest.raises(ParameterError, match=r"slope_per_s and correction.u_scale_rad_s2 both"):
        spec(
            controllers=["tdc-flc"],
            points=[{"correction.slope_per_s": 10.0, "correction.u_scale_rad_s2": 5.0}],
        ).expand()
    with pytest.warns(DeprecationWarning, match="'correction.flc_slope' is renamed"):
        old = spec(controllers=["tdc-flc"], points=[{"correction.flc_slope": 10.0}])
    assert old.points == ((("correction.slope_per_s", 10.0),),)  # the old name, read as new


def test_toml_syntax_errors_name_the_line():
    with pytest.raises(FileFormatError, match=r"x\.toml is not valid TOML.*line 2"):
        parse_spec('preset = "paper-ankle"\nseeds = = [0]\n', where="x.toml")


def test_dotted_keys_nested_tables_and_ranges_read_alike():
    text = """
preset = "paper-ankle"
controllers = ["tdc-ivf"]
seeds = { start = 3, count = 2 }
[grid]
correction.ivf_gain = { log10_from = 1.0, log10_to = 2.0, log10_step = 0.5 }
"controller.kd" = { from = 10.0, to = 30.0, step = 10.0 }
"""
    s = parse_spec(text)
    assert s.seeds == (3, 4)
    g = dict(s.grid)
    assert g["correction.ivf_gain"] == (10.0, 10.0**1.5, 100.0)
    assert g["controller.kd"] == (10.0, 20.0, 30.0)


def test_random_samples_are_seeded_and_inside_their_bounds():
    r = {
        "count": 50,
        "seed": 7,
        "controller.kp": {"uniform": [50.0, 150.0]},
        "disturbance.noise_power": {"log_uniform": [1e-4, 1e-2]},
        "controller.reset_s_on_support_change": {"choice": [True, False]},
    }
    a, b = spec(random=r).cells(), spec(random=r).cells()
    assert a == b and len(a) == 50
    assert all(50.0 <= c["controller.kp"] <= 150.0 for c in a)
    assert all(1e-4 <= c["disturbance.noise_power"] <= 1e-2 for c in a)
    assert {c["controller.reset_s_on_support_change"] for c in a} == {True, False}
    assert spec(random={**r, "seed": 8}).cells() != a


def test_grid_points_and_samples_add_up_and_repeats_run_once():
    s = spec(
        grid={"controller.kp": [50.0, 100.0]},
        points=[{"controller.kp": 50.0}, {"controller.kd": 10.0}],
        random={"count": 2, "seed": 0, "controller.kd": {"uniform": [5.0, 6.0]}},
    )
    assert s.n_cells == 6
    assert len(s.cells()) == 5  # the point kp = 50 is a grid cell already


def test_shipped_reproduce_specs_are_reproduces_monte_carlo():
    folder = files("tdcflc.sweep") / "specs"
    for name, seeds, quick in (("reproduce.toml", 20, False), ("reproduce-quick.toml", 3, True)):
        s = parse_spec((folder / name).read_text(encoding="utf-8"))
        runs = s.expand()
        expected = {
            (p, st.name, c, seed)
            for p in ex.PRESET_NAMES
            for st in ex.get_preset(p).settings
            if st.reproduce
            for c in st.controller_list()
            for seed in range(seeds)
        }
        assert {(r.preset, r.setting, r.controller, r.seed) for r in runs} == expected
        assert all(r.overrides == () and r.quick is quick for r in runs)


def test_shipped_correction_grids_are_the_log_grids_they_say():
    """tune-*.toml: each correction's gains on log grids half a decade apart, on the training
    seeds, with plain TDC (which ignores them) once per seed as the reference."""
    folder = files("tdcflc.sweep") / "specs"

    def decades(lo, hi):
        return [10.0 ** round(lo + 0.5 * i, 6) for i in range(round((hi - lo) / 0.5) + 1)]

    grids = {
        "tune-ivf.toml": ("tdc-ivf", {"correction.ivf_gain": decades(1.0, 4.5)}),
        "tune-tsm.toml": (
            "tdc-tsm",
            {
                "correction.tsm_gain": decades(1.0, 4.5),
                "correction.tsm_power": [1.0 - 10.0**u for u in (-2.0, -1.5, -1.0, -0.5)],
            },
        ),
        "tune-flc.toml": (
            "tdc-flc",
            {
                "correction.slope_per_s": decades(0.5, 4.5),
                "correction.s_scale_rad_s": decades(-1.5, 3.5),
                "correction.ds_scale_rad_s": decades(-1.5, 1.5),
            },
        ),
    }
    for name, (ctrl, axes) in grids.items():
        s = parse_spec((folder / name).read_text(encoding="utf-8"))
        assert s.seeds == tuning.TRAIN_SEEDS and set(s.controllers) == {"tdc", ctrl}
        runs = s.expand()
        for axis, values in axes.items():
            # slope_per_s is resolved back from S_u: equal to 12 digits, not to the last bit
            got = sorted(
                {float(f"{dict(r.values)[axis]:.12g}") for r in runs if r.controller == ctrl}
            )
            assert got == pytest.approx(sorted(values), rel=1e-12), (name, axis)
        n_cells = int(np.prod([len(v) for v in axes.values()]))
        assert sum(r.controller == ctrl for r in runs) == n_cells * len(s.seeds)
        assert sum(r.controller == "tdc" for r in runs) == len(s.seeds)


def test_every_error_is_a_tdcflc_error():
    for bad in ({"preset": "paper-knee"}, {"grid": {"x": 1}}, {"seeds": "x"}):
        with pytest.raises(TdcflcError):
            spec(**bad)


def test_a_registered_controller_is_sweepable_and_changes_no_other_key():
    from tdcflc.control import register_controller, tdc_entry, unregister_controller
    from tdcflc.control.corrections import LinearCorrection

    one = {"settings": ["mbar-model"], "grid": {"correction.ivf_gain": [10.0]}}
    before = spec(controllers=["tdc", "tdc-ivf"], **one).expand()
    register_controller(
        tdc_entry(
            "tdc-lin2", "TDC-LIN2", "#123456", "a test", lambda d: LinearCorrection(d.ivf_gain)
        )
    )
    try:
        s = spec(controllers=["tdc", "tdc-ivf", "tdc-lin2"], **one)
        runs = {r.controller: r for r in s.expand()}
        assert {r.key for r in before} == {runs["tdc"].key, runs["tdc-ivf"].key}
        # the registry cannot say which parameters a new controller reads: it gets every one
        values = dict(runs["tdc-lin2"].values)
        assert values["correction.ivf_gain"] == 10.0 and values["pd.kp_nm_rad"] is not None
    finally:
        unregister_controller("tdc-lin2")


def test_setting_controllers_runs_only_a_settings_own_controllers():
    """paper-ankle's noise-1ms runs tdc, tdc-ivf and tdc-flc only (its own list)."""
    base = {"preset": "paper-ankle", "settings": ["noise-1ms"], "controllers": ["pd", "tdc"]}
    base["seeds"] = [0]
    every = spec_from_dict(base).expand()
    own = spec_from_dict({**base, "setting_controllers": True}).expand()
    assert sorted(r.controller for r in every) == ["pd", "tdc"]
    assert [r.controller for r in own] == ["tdc"]
    assert "setting_controllers" not in spec_from_dict(base).to_json()  # digests unchanged
    with pytest.raises(ParameterError, match="setting_controllers must be true or false"):
        spec_from_dict({**base, "setting_controllers": "yes"})


def test_controllers_all_is_every_registered_controller_in_order():
    s = parse_spec('name = "x"\npreset = "paper-ankle"\ncontrollers = "all"\nseeds = [0]\n')
    from tdcflc.control import controller_names

    assert s.controllers == controller_names()
    with pytest.raises(LookupNameError, match="controller 'every' is unknown"):
        parse_spec('name = "x"\npreset = "paper-ankle"\ncontrollers = "every"\nseeds = [0]\n')


_HEAD = 'preset = "paper-ankle"\ncontrollers = ["tdc-ivf"]\n'
_DEEP = 100_000


@pytest.mark.parametrize(
    ("text", "error", "message"),
    [
        (_HEAD + 'seeds = [0]\n[grid]\n"correction.design" = ' + "{a = " * _DEEP + "1"
         + "}" * _DEEP, FileFormatError, "nested deeper than the TOML reader can follow"),
        (_HEAD + 'seeds = [0]\n[grid]\n"correction.design" = ' + "[" * _DEEP + "1" + "]" * _DEEP,
         FileFormatError, "nested deeper than the TOML reader can follow"),
        (_HEAD + "seeds = [0]\n[grid]\n\"correction.design\" = '" + '{"a": ' * _DEEP + "1"
         + "}" * _DEEP + "'", ParameterError, "nests tables or arrays more than 8 deep"),
        (_HEAD + 'seeds = [0]\n[grid]\n"correction.design" = ' + "{a = " * 40 + "1" + "}" * 40,
         ParameterError, "nests tables or arrays more than 8 deep"),
        (_HEAD + 'seeds = [0]\n[grid]\n"controller.kp" = { log10_from = 1.0, log10_to = 400.0, '
         "log10_step = 1.0 }", ParameterError, r"10 \*\* 400 is beyond a float"),
        (_HEAD + 'seeds = [0]\n[grid]\n"controller.kp" = { from = -1e308, to = 1e308, '
         "step = 1e-300 }", ParameterError, r"more than 10\^18 values; at most 1,000,000"),
        (_HEAD + 'seeds = [0]\n[random]\ncount = 2\nseed = 0\n"controller.kp" = '
         "{ uniform = [-1.7e308, 1.7e308] }", ParameterError, "high - low is beyond a float"),
        (_HEAD + "seeds = { start = 0, count = 100000000 }", ParameterError,
         "seeds.count = 100,000,000 is more than max_runs = 1,000,000"),
        (_HEAD + "seeds = { start = 0, count = 1000000000000 }", ParameterError,
         "seeds.count = 1,000,000,000,000 is more than max_runs"),
        (_HEAD + "max_runs = 100000000\nseeds = { start = 0, count = 1000000000000 }",
         ParameterError, "more than 1,000,000, the most seeds a spec may have"),
        (_HEAD + "max_runs = 1000000000000\nseeds = [0]", ParameterError,
         "max_runs must be between 1 and 100,000,000"),
        (_HEAD + "seeds = { start = 9223372036854775807, count = 2 }", ParameterError,
         "beyond the largest seed 9223372036854775807"),
    ],
)  # fmt: skip
def test_hostile_specs_are_refused_with_the_package_error_before_anything_is_made(
    text, error, message
):
    import tracemalloc

    tracemalloc.start()
    try:
        with pytest.raises(error, match=message):
            parse_spec(text)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50e6 + 4 * len(text)  # refused from the numbers, never expanded


def test_a_spec_file_that_is_not_utf8_names_the_file_and_the_line(tmp_path):
    from tdcflc.sweep.spec import load_spec

    f = tmp_path / "latin1.toml"
    f.write_bytes('name = "x"\n# K\xfcrzel\npreset = "paper-ankle"\n'.encode("latin-1"))
    with pytest.raises(FileFormatError, match=rf"{f}: line 2: byte 0xfc is not UTF-8"):
        load_spec(f)
