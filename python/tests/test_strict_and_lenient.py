"""Rule 5: the Python door is as strict as the command line and as lenient
as numpy. Any array numpy converts to float64 (float32, integers, the other
byte order, a strided view) gives what the same values as a list give;
what is not real numbers is a TypeError naming the argument; a scenario
path that names no file is reported as missing, with `dfacs simulate`'s
message."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import dfacs

ROOT = pathlib.Path(__file__).resolve().parents[2]
DFACS = os.environ.get("DFACS_BIN", str(ROOT / "target/release/dfacs"))

CALLS = {"rhs": dfacs.rhs, "jacobians": dfacs.jacobians, "jacobian_values": dfacs.jacobian_values}


def forms(values):
    """`values` (float64) as numpy holds them in other forms: each form's
    name and array."""
    doubled = np.repeat(values, 2)
    return {
        "float32": values.astype(np.float32),
        "big-endian": values.astype(">f8"),
        "strided": doubled[::2],
        "integer": np.rint(values).astype(np.int64),
    }


@pytest.mark.parametrize("call", CALLS.values(), ids=CALLS.keys())
@pytest.mark.parametrize("argument", ["x", "u", "w"])
def test_a_numeric_1d_array_gives_what_its_list_gives(call, argument):
    rng = np.random.default_rng(3)
    x = dfacs.nominal_state()
    base = {"x": x, "u": 1e-6 * rng.standard_normal(dfacs.NU),
            "w": 1e-9 * rng.standard_normal(dfacs.NW)}
    for name, array in forms(base[argument]).items():
        if argument == "x" and name == "integer":
            continue  # an integer state has no unit quaternion
        args = dict(base, **{argument: array})
        as_list = dict(base, **{argument: array.tolist()})
        got = call(0.0, args["x"], args["u"], args["w"])
        want = call(0.0, as_list["x"], as_list["u"], as_list["w"])
        for g, v in zip(got if isinstance(got, tuple) else (got,),
                        want if isinstance(want, tuple) else (want,)):
            assert np.array_equal(g, v), f"{argument} as {name}"


def test_a_strided_parameter_vector_is_taken():
    p = dfacs.Params.taiji().flat
    doubled = np.repeat(p, 2)
    assert np.array_equal(dfacs.Params(doubled[::2]).flat, p)
    assert np.array_equal(dfacs.Params(p.astype(">f8")).flat, p)


@pytest.mark.parametrize("call", CALLS.values(), ids=CALLS.keys())
def test_what_is_not_real_numbers_is_a_type_error(call):
    x = dfacs.nominal_state()
    for bad in (np.array(["a"] * dfacs.NX), ["a"] * dfacs.NX, x.astype(complex)):
        with pytest.raises(TypeError, match=r"^x: expected real numbers"):
            call(0.0, bad)
    with pytest.raises(TypeError, match=r"^u: expected real numbers"):
        call(0.0, x, np.array(["a"] * dfacs.NU))


@pytest.mark.skipif(not os.path.exists(DFACS), reason="needs target/release/dfacs")
@pytest.mark.parametrize("call", CALLS.values(), ids=CALLS.keys())
def test_a_non_finite_time_is_refused_as_the_command_line_refuses_it(call):
    x = dfacs.nominal_state()
    for t in (float("nan"), float("inf"), -float("inf")):
        with pytest.raises(ValueError, match=r"^t: not a finite number$"):
            call(t, x)
        with pytest.raises(ValueError, match=r"^t: not a finite number$"):
            call(t, np.tile(x, (2, 1)))


@pytest.mark.skipif(not os.path.exists(DFACS), reason="needs target/release/dfacs")
def test_a_missing_scenario_file_is_reported_missing(tmp_path):
    missing = tmp_path / "misspelt.toml"
    out = subprocess.run([DFACS, "simulate", str(missing), "-o", str(tmp_path / "run")],
                         capture_output=True, text=True)
    assert out.returncode == 2
    for scenario in (str(missing), missing):
        with pytest.raises(ValueError) as err:
            dfacs.simulate(scenario)
        assert out.stderr.strip() == f"dfacs: error: {err.value}"
        assert "No such file" in str(err.value)
    with pytest.raises(ValueError, match="No such file"):
        dfacs.linearize(scenario=str(missing))
    # One line of TOML is still a scenario, read as TOML text.
    with pytest.raises(ValueError, match=r"^scenario:1:1: missing field `name`"):
        dfacs.simulate("span = -1.0")
