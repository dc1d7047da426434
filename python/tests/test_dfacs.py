"""The dfacs package against the independent 50-digit vectors, the dfacs
command line, scipy's solve_ivp and its own linear model."""

import json
import os
import pathlib
import re
import subprocess
import warnings

import numpy as np
import pytest

import dfacs

ROOT = pathlib.Path(__file__).resolve().parents[2]
VECTORS = json.loads((ROOT / "tests/data/rhs-vectors.json").read_text())
DFACS = os.environ.get("DFACS_BIN", str(ROOT / "target/release/dfacs"))


def block_of(name):
    # A signal name is its block's name with the component (r_M1_3).
    return re.sub(r"_\d+$", "", name)


def block_scaled_error(got, want, names):
    """Largest |got - want| over the largest |want| of its block."""
    worst = 0.0
    for block in dict.fromkeys(block_of(n) for n in names):
        idx = [i for i, n in enumerate(names) if block_of(n) == block]
        scale = max(np.max(np.abs(want[idx])), 1e-300)
        worst = max(worst, np.max(np.abs(got[idx] - want[idx])) / scale)
    return worst


def reorder(values, file_names, layout_names):
    # The reference file spells docs/model.md's element names (r_M1.3).
    table = dict(zip(map(dfacs.signal_name, file_names), values))
    return np.array([table[n] for n in layout_names])


@pytest.mark.parametrize("vector", VECTORS["vectors"], ids=lambda v: v["label"])
def test_rhs_matches_the_50_digit_vectors(vector):
    p = dfacs.Params.taiji(vector["params"])
    x = reorder(vector["x"], VECTORS["x_names"], dfacs.X_NAMES)
    u = reorder(vector["u"], VECTORS["u_names"], dfacs.U_NAMES)
    w = reorder(vector["w"], VECTORS["w_names"], dfacs.W_NAMES)
    want = reorder(vector["xdot"], VECTORS["x_names"], dfacs.X_NAMES)
    got = dfacs.rhs(vector["t"], x, u, w, params=p)
    assert block_scaled_error(got, want, dfacs.X_NAMES) <= 1e-12


# States perturbed by 1e-6 of each entry: some quaternions are off unit
# length by more than the warning's 1e-6, as meant.
@pytest.mark.filterwarnings("ignore::dfacs.QuaternionWarning")
def test_a_batch_equals_its_rows_bit_for_bit():
    rng = np.random.default_rng(7)
    x = dfacs.nominal_state()
    xs = x + 1e-6 * rng.standard_normal((50, dfacs.NX)) * np.maximum(np.abs(x), 1.0)
    us = 1e-5 * rng.standard_normal((50, dfacs.NU))
    batch = dfacs.rhs(0.0, xs, us)
    for k in range(50):
        assert np.array_equal(batch[k], dfacs.rhs(0.0, xs[k], us[k]))
    jx, ju, jw = dfacs.jacobians(0.0, xs, us)
    assert jx.shape == (50, dfacs.NX, dfacs.NX) and ju.shape == (50, dfacs.NX, dfacs.NU)
    one = dfacs.jacobians(0.0, xs[3], us[3])
    assert np.array_equal(jx[3], one[0]) and np.array_equal(jw[3], one[2])
    # One u for every state is that u in each row.
    shared = dfacs.rhs(0.0, xs, us[7])
    assert np.array_equal(shared, dfacs.rhs(0.0, xs, np.tile(us[7], (50, 1))))
    with pytest.raises(ValueError, match=r"^u: one row for every state or one per state \(50\), got 2$"):
        dfacs.rhs(0.0, xs, us[:2])


@pytest.mark.skipif(not os.path.exists(DFACS), reason="needs target/release/dfacs")
def test_values_equal_the_command_line():
    p = dfacs.Params.taiji({"m_S": 500.0, "assemblies": [{}, {"k_p": 0.02}]})
    x = dfacs.nominal_state(p)
    u = np.zeros(dfacs.NU)
    u[0] = 1e-5
    request = {"t": 12.5, "x": x.tolist(), "u": u.tolist(), "params": p.to_dict(),
               "jacobians": True}
    out = subprocess.run([DFACS, "rhs"], input=json.dumps(request), capture_output=True,
                         text=True, check=True)
    cli = json.loads(out.stdout)
    assert np.array_equal(np.array(cli["xdot"]), dfacs.rhs(12.5, x, u, params=p))
    jx, ju, _ = dfacs.jacobians(12.5, x, u, params=p)
    assert np.array_equal(np.array(cli["jac_x"]), jx)
    assert np.array_equal(np.array(cli["jac_u"]), ju)


@pytest.mark.skipif(not os.path.exists(DFACS), reason="needs target/release/dfacs")
def test_bad_input_has_the_command_lines_message():
    x = dfacs.nominal_state()[:5]
    with pytest.raises(ValueError) as err:
        dfacs.rhs(0.0, x)
    out = subprocess.run([DFACS, "rhs"], input=json.dumps({"t": 0, "x": x.tolist()}),
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip() == f"dfacs: error: {err.value}"


def cli_rhs(request):
    """`dfacs rhs` of `request` (a dict): its exit status, its response (or
    None) and its stderr lines without the `dfacs: ` prefix."""
    out = subprocess.run([DFACS, "rhs"], input=json.dumps(request), capture_output=True,
                         text=True)
    lines = [line.removeprefix("dfacs: ") for line in out.stderr.splitlines()]
    return out.returncode, (json.loads(out.stdout) if out.returncode == 0 else None), lines


def block_indices(name):
    return [i for i, n in enumerate(dfacs.X_NAMES) if block_of(n) == name]


CALLS = {"rhs": dfacs.rhs, "jacobians": dfacs.jacobians, "jacobian_values": dfacs.jacobian_values}


@pytest.mark.skipif(not os.path.exists(DFACS), reason="needs target/release/dfacs")
@pytest.mark.parametrize("call", CALLS.values(), ids=CALLS.keys())
def test_a_zero_quaternion_is_refused_as_the_command_line_refuses_it(call):
    x = dfacs.nominal_state()
    x[block_indices("q_M1")] = 0.0
    status, _, stderr = cli_rhs({"t": 0, "x": x.tolist()})
    assert status == 2
    with pytest.raises(ValueError) as err:
        call(0.0, x)
    assert [f"error: {err.value}"] == stderr
    assert str(err.value).startswith("x.q_M1: |q| = 0 is outside")
    # A batch names the row.
    xs = np.tile(dfacs.nominal_state(), (3, 1))
    xs[2, block_indices("q_M1")] = 0.0
    with pytest.raises(ValueError, match=r"^x\[2\]\.q_M1: \|q\| = 0 is outside"):
        call(0.0, xs)
    with pytest.raises(ValueError, match=r"^t: not a finite number$"):
        call(float("nan"), dfacs.nominal_state())


@pytest.mark.skipif(not os.path.exists(DFACS), reason="needs target/release/dfacs")
@pytest.mark.parametrize("call", CALLS.values(), ids=CALLS.keys())
def test_an_off_unit_quaternion_warns_as_the_command_line_does(call):
    x = dfacs.nominal_state()
    x[block_indices("q_s")] *= 1.001
    status, response, stderr = cli_rhs({"t": 0, "x": x.tolist()})
    assert status == 0 and len(stderr) == 1 and stderr[0].startswith("warning: x.q_s: |q| = 1.001")
    with pytest.warns(dfacs.QuaternionWarning) as record:
        got = call(0.0, x)
    assert [f"warning: {w.message}" for w in record] == stderr
    assert record[0].filename == __file__  # raised at the caller
    if call is dfacs.rhs:
        assert np.array_equal(got, np.array(response["xdot"]))
    assert issubclass(dfacs.QuaternionWarning, UserWarning)
    with warnings.catch_warnings():
        warnings.simplefilter("error", dfacs.QuaternionWarning)
        with pytest.raises(dfacs.QuaternionWarning):
            call(0.0, x)
    # A batch warns once per block: its first row, and how many more.
    xs = np.tile(dfacs.nominal_state(), (4, 1))
    xs[1, block_indices("q_s")] *= 1.001
    xs[3, block_indices("q_s")] *= 0.99
    xs[3, block_indices("q_M2")] *= 1.01
    with pytest.warns(dfacs.QuaternionWarning) as record:
        call(0.0, xs)
    messages = [str(w.message) for w in record]
    assert len(messages) == 2
    assert messages[0].startswith("x[1].q_s: |q| = 1.001")
    assert messages[0].endswith("(and in 1 more row of the batch)")
    assert messages[1].startswith("x[3].q_M2: |q| = 1.01") and "more row" not in messages[1]


@pytest.mark.skipif(not os.path.exists(DFACS), reason="needs target/release/dfacs")
def test_params_may_be_a_dict_of_overrides():
    overrides = {"m_S": 500.0, "assemblies": [{}, {"k_p": 0.02}]}
    p = dfacs.Params.taiji(overrides)
    x = dfacs.nominal_state(overrides)
    assert np.array_equal(x, dfacs.nominal_state(p))
    parts = lambda v: v if isinstance(v, tuple) else (v,)  # noqa: E731
    for call in CALLS.values():
        got, want = parts(call(0.0, x, params=overrides)), parts(call(0.0, x, params=p))
        assert len(got) == len(want) and all(map(np.array_equal, got, want))
    u = np.zeros(dfacs.NU)
    u[0] = 1e-5  # a thrust, which m_S scales
    xdot = dfacs.rhs(3.0, x, u, params=overrides)
    assert not np.array_equal(xdot, dfacs.rhs(3.0, x, u))
    status, response, _ = cli_rhs({"t": 3.0, "x": x.tolist(), "u": u.tolist(),
                                   "params": overrides})
    assert status == 0 and np.array_equal(np.array(response["xdot"]), xdot)
    assert np.array_equal(dfacs.linearize(overrides).A, dfacs.linearize(p).A)
    # Refused with the command line's message.
    bad = {"assemblies": [{}, {"k_p": -1.0}]}
    status, _, stderr = cli_rhs({"t": 0, "x": x.tolist(), "params": bad})
    assert status == 2
    with pytest.raises(ValueError) as err:
        dfacs.rhs(0.0, x, params=bad)
    assert [f"error: {err.value}"] == stderr


FREE_FLIGHT = """
name = "free"
span = 200.0
output_interval = 50.0
[initial]
r_M1 = [1e-6, -2e-6, 0.5e-6]
dtheta_s = [1e-5, 0.0, -2e-5]
zeta1 = 1e-3
[integrator]
method = "dop853"
rtol = 1e-13
[integrator.atol]   # far below each block's size, so that rtol sets the error
r_s = 1e-6
v_s = 1e-12
q_s = 1e-15
w_s = 1e-20
r_M1 = 1e-18
v_M1 = 1e-21
q_M1 = 1e-15
w_M1 = 1e-20
r_M2 = 1e-18
v_M2 = 1e-21
q_M2 = 1e-15
w_M2 = 1e-20
zeta1 = 1e-17
dzeta1 = 1e-20
zeta2 = 1e-17
dzeta2 = 1e-20
"""


def test_solve_ivp_agrees_with_simulate():
    from scipy.integrate import solve_ivp

    run = dfacs.simulate(FREE_FLIGHT)
    assert run["status"] == "complete"
    t, x = run["t"], run["x"]
    sol = solve_ivp(lambda t, y: dfacs.rhs(t, y), (0.0, 200.0), x[0], method="DOP853",
                    rtol=1e-12, atol=1e-18, t_eval=t)
    assert sol.success
    for k in range(len(t)):
        # quaternions: the model uses q/|q|; solve_ivp does not renormalise.
        assert block_scaled_error(sol.y[:, k], x[k], dfacs.X_NAMES) <= 1e-9, t[k]


def test_to_control_has_the_linear_models_poles():
    control = pytest.importorskip("control")
    lin = dfacs.linearize()
    sys = lin.to_control()
    assert list(sys.state_labels) == list(lin.state_names)
    assert list(sys.input_labels)[:3] == ["F_T_1", "F_T_2", "F_T_3"]
    poles = list(sys.poles())
    largest = max(abs(lin.eigenvalues))
    for e in lin.eigenvalues:
        k = min(range(len(poles)), key=lambda i: abs(poles[i] - e))
        assert abs(poles[k] - e) <= 1e-9 * largest
        poles.pop(k)
    assert lin.model_derive_sha256 and lin.to_control(discrete=True).dt == lin.Ts


# States perturbed by 1e-6 of each entry: some quaternions are off unit
# length by more than the warning's 1e-6, as meant.
@pytest.mark.filterwarnings("ignore::dfacs.QuaternionWarning")
def test_sparse_values_fill_the_dense_jacobians():
    from scipy.sparse import csc_matrix

    rng = np.random.default_rng(3)
    x = dfacs.nominal_state()
    xs = x + 1e-6 * rng.standard_normal((4, dfacs.NX)) * np.maximum(np.abs(x), 1.0)
    us = 1e-5 * rng.standard_normal((4, dfacs.NU))
    dense = dfacs.jacobians(2.0, xs, us)
    values = dfacs.jacobian_values(2.0, xs, us)
    for key, d, v in zip("xuw", dense, values):
        pattern = dfacs.JACOBIAN_PATTERNS[key]
        assert v.shape == (4, len(pattern.indices))
        for k in range(4):
            m = pattern.csc(v[k])
            assert isinstance(m, csc_matrix) and m.has_sorted_indices
            # The fused function and the separate Jacobians, bit for bit;
            # every entry outside the pattern is zero in the dense form.
            assert np.array_equal(m.toarray(), d[k]), key
    one = dfacs.jacobian_values(2.0, xs[1], us[1])
    assert np.array_equal(one[0], values[0][1])


def scenario_dict(text):
    import tomllib

    return tomllib.loads(text)


def test_simulate_takes_text_a_path_and_a_dict_alike(tmp_path):
    path = tmp_path / "free.toml"
    path.write_text(FREE_FLIGHT)
    runs = [dfacs.simulate(FREE_FLIGHT), dfacs.simulate(path), dfacs.simulate(str(path)),
            dfacs.simulate(scenario_dict(FREE_FLIGHT))]
    for run in runs[1:]:
        for key in "txuw":
            assert np.array_equal(run[key], runs[0][key]), key
    run = runs[0]
    rows = len(run["t"])
    assert run["x"].shape == (rows, dfacs.NX) and run["u"].shape == (rows, dfacs.NU)
    assert run["w"].shape == (rows, dfacs.NW) and not run["u"].any() and not run["w"].any()
    meta = runs[1]["metadata"]
    assert meta["origin"] == str(path) and meta["status"] == "complete"
    assert meta["work"]["rows"] == rows and meta["model"]["derive_sha256"]
    assert meta["scenario"]["params"]["m_S"] == dfacs.Params.taiji().to_dict()["m_S"]
    assert "files" not in meta


def test_recorded_inputs_are_those_that_moved_the_state():
    from scipy.integrate import solve_ivp

    scenario = scenario_dict(FREE_FLIGHT)
    scenario["control"] = {"u0": {"F_T": np.array([1e-6, -2e-6, 0.5e-6]), "tau_1": 1e-9}}
    scenario["disturbance"] = [{"type": "constant", "w": {"F_DM1": [1e-14, 0.0, -3e-14]}}]
    run = dfacs.simulate(scenario)
    u, w = run["u"], run["w"]
    assert np.array_equal(u, np.broadcast_to(u[0], u.shape)) and u[0, 0] == 1e-6
    assert np.array_equal(w, np.broadcast_to(w[0], w.shape)) and np.count_nonzero(w[0]) == 2
    sol = solve_ivp(lambda t, y: dfacs.rhs(t, y, u[0], w[0]), (0.0, 200.0), run["x"][0],
                    method="DOP853", rtol=1e-12, atol=1e-18, t_eval=run["t"])
    for k in range(len(run["t"])):
        assert block_scaled_error(sol.y[:, k], run["x"][k], dfacs.X_NAMES) <= 1e-9


@pytest.mark.skipif(not os.path.exists(DFACS), reason="needs target/release/dfacs")
def test_a_bad_scenario_has_the_command_lines_message(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(FREE_FLIGHT.replace("span = 200.0", "span = -1.0"))
    with pytest.raises(ValueError) as err:
        dfacs.simulate(path)
    out = subprocess.run([DFACS, "simulate", str(path), "-o", str(tmp_path / "run")],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip() == f"dfacs: error: {err.value}"
    bad = scenario_dict(FREE_FLIGHT)
    bad["initial"]["zeta1"] = float("inf")
    with pytest.raises(ValueError, match=r"^scenario dict: initial.zeta1: must be finite"):
        dfacs.simulate(bad)


def test_ctrl_c_stops_a_long_simulate():
    import signal
    import sys
    import time

    # 1e7 RK4 steps of free flight: tens of seconds.
    code = (
        # SIGINT may be inherited as ignored (a CI script started with &):
        # the child takes Python's own handler, as an interactive one has.
        "import dfacs, signal, sys\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "print('running', flush=True)\n"
        "try:\n"
        "    dfacs.simulate('name = \"long\"\\nspan = 1.0e5\\noutput_interval = 100.0\\n'\n"
        "                   '[integrator]\\nmethod = \"rk4\"\\nstep = 0.01\\n')\n"
        "except KeyboardInterrupt as e:\n"
        "    print('stopped:', e, flush=True)\n"
        "    sys.exit(3)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "running"
    time.sleep(1.0)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=60)
    assert child.returncode == 3, out
    assert out.startswith("stopped: the run was interrupted after the step to t = "), out
    # The watcher asks every 50 ms; the step that is running then ends.
    assert time.monotonic() - sent < 10.0


def test_a_flown_controller_s_signals_come_back():
    text = (ROOT / "scenarios" / "taiji-closed-loop.toml").read_text()
    run = dfacs.simulate(text.replace("span = 86400.0", "span = 20.0"))
    rows = len(run["t"])
    assert run["y"].shape == (rows, len(run["y_names"])) and "r_M1_1" in run["y_names"]
    assert run["u_command"].shape[0] == rows and run["u_command_names"][0] == "F_T_1"
    assert run["xc"].shape[0] == rows and run["saturated"].shape == run["u_command"].shape
    # Saturated samples per 10 s interval: whole numbers, at most its 100
    # samples (the first row closes no interval).
    sat = run["saturated"]
    assert np.array_equal(sat, np.round(sat)) and sat.min() >= 0 and sat.max() <= 100
    assert not sat[0].any()
    assert np.all(np.isfinite(run["xc"]))
