"""One run, one verdict: `dfacs.simulate` flies and judges a scenario
through the same run library as `dfacs simulate`, so its verdict is the
command line's and its run folder the command line's, file for file."""

import filecmp
import json
import os
import pathlib
import subprocess
import warnings

import numpy as np
import pytest

import dfacs

ROOT = pathlib.Path(__file__).resolve().parents[2]
DFACS = os.environ.get("DFACS_BIN", str(ROOT / "target/release/dfacs"))
SHIPPED = (ROOT / "scenarios" / "taiji-closed-loop.toml").read_text()

# Long enough for the requirement's lowest bin (0.1 mHz) and the budget,
# short enough for a test.
SPAN = "span = 20000.0"

needs_cli = pytest.mark.skipif(not os.path.exists(DFACS), reason="needs target/release/dfacs")


def run_json_without_door_and_wall(path):
    record = json.loads(path.read_text())
    del record["door"]
    del record["work"]["wall_seconds"]
    return record


@needs_cli
def test_the_python_run_folder_is_the_command_line_s(tmp_path):
    scenario = tmp_path / "hours.toml"
    scenario.write_text(SHIPPED.replace("span = 86400.0", SPAN))
    cli, py = tmp_path / "cli", tmp_path / "python"
    out = subprocess.run([DFACS, "simulate", "-q", "-o", str(cli), str(scenario)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    run = dfacs.simulate(scenario, output=py)
    assert run.folder == str(py) and run.status == "complete"
    files = sorted(p.name for p in cli.iterdir())
    assert files == sorted(p.name for p in py.iterdir())
    # The whole closed-loop folder: the judging files and every figure.
    for needed in ("compliance.json", "budget.json", "controller.npz", "loops.png", "asd.png",
                   "budget.png", "history.npz", "tm1.png"):
        assert needed in files, needed
    for name in files:
        if name == "run.json":
            continue
        assert filecmp.cmp(cli / name, py / name, shallow=False), name
    # run.json differs in the door and the wall time alone.
    cli_record = json.loads((cli / "run.json").read_text())
    assert cli_record["door"] == "dfacs simulate"
    assert json.loads((py / "run.json").read_text())["door"] == "dfacs.simulate (Python)"
    assert run_json_without_door_and_wall(cli / "run.json") == \
        run_json_without_door_and_wall(py / "run.json")
    # The result holds what the folder holds.
    assert run.compliance == json.loads((cli / "compliance.json").read_text())
    assert run.budget == json.loads((cli / "budget.json").read_text())
    assert run.loops == json.loads((cli / "controller.json").read_text())
    assert run.requirement_met is run.compliance["pass"]
    assert run.stability["verdict"] == "stable" and cli_record["loop"] == run.stability
    history = np.load(cli / "history.npz")
    for key in ("t", "x", "u", "w", "y", "xc"):
        assert np.array_equal(history[key], run[key]), key
    assert run.summary.startswith("dfacs simulate: taiji-closed-loop (")
    assert "requirement met" in run.summary or "requirement NOT met" in run.summary


def test_the_verdict_of_a_run_without_a_folder():
    run = dfacs.simulate(SHIPPED.replace("span = 86400.0", "span = 20.0"))
    assert run.folder is None and run.status == "complete"
    # Too short for a spectrum: the verdict says so rather than guessing.
    assert run.compliance["not_judged"].startswith("no spectrum: no spectrum bin lies in the band")
    assert run.requirement_met is None
    assert run.stability["verdict"] == "stable" and run.stability["largest_modulus"] < 1.0
    assert [len(e["offset"]) for e in run.excursions] == [3, 3]
    assert set(run.saturated) == set(run.signal_names["u_command"])
    assert set(run.effort) >= {"F_T", "M_T"}
    poles = run.loops["flown"]["closed_loop_poles"]
    assert max(p["modulus"] for p in poles) == run.stability["largest_modulus"]
    assert not run.violated


def test_an_unstable_loop_warns(tmp_path):
    lqg = dfacs.simulate(SHIPPED.replace("span = 86400.0", "span = 20.0"), output=tmp_path / "lqg")
    assert lqg.stability["verdict"] == "stable"
    flipped = dict(np.load(tmp_path / "lqg" / "controller.npz"))
    flipped["Cc"], flipped["Dc"] = -flipped["Cc"], -flipped["Dc"]
    np.savez(tmp_path / "flipped.npz", **flipped)
    start = SHIPPED.index("[controller]")
    end = SHIPPED.index("# What the controller measures")
    text = (SHIPPED[:start] + '[controller]\ntype = "state-space"\nfile = "flipped.npz"\n\n'
            + SHIPPED[end:]).replace("span = 86400.0", "span = 30.0")
    scenario = tmp_path / "flipped.toml"
    scenario.write_text(text)
    with pytest.warns(dfacs.UnstableLoopWarning, match="UNSTABLE on the truth model"):
        run = dfacs.simulate(scenario)
    assert run.stability["verdict"] == "unstable" and run.stability["largest_modulus"] > 1.0
    assert run.violated and run.metadata["loop"] == run.stability
    assert run.summary.splitlines()[1].strip().startswith("the flown loop is UNSTABLE")
    # A category users can filter.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", category=dfacs.UnstableLoopWarning)
        # A 30 s run cannot resolve the requirement's 0.1-30 mHz band: said, as it must be.
        warnings.filterwarnings("ignore", "the requirement is not judged", dfacs.RunWarning)
        dfacs.simulate(scenario)


@needs_cli
def test_a_failed_design_is_the_command_line_s_failure(tmp_path):
    scenario = tmp_path / "slow.toml"
    scenario.write_text(SHIPPED.replace("span = 86400.0", "span = 10.0")
                        .replace("estimator_ratio = 3.0 ", "estimator_ratio = 1e-9 "))
    with pytest.raises(RuntimeError) as err:
        dfacs.simulate(scenario)
    out = subprocess.run([DFACS, "simulate", "-o", str(tmp_path / "run"), str(scenario)],
                         capture_output=True, text=True)
    assert out.returncode == 1
    assert out.stderr.strip() == f"dfacs: error: {err.value}"
    assert "Riccati equation" in str(err.value)


@needs_cli
def test_linearize_a_scenario_as_the_command_line(tmp_path):
    scenario = ROOT / "scenarios" / "taiji-closed-loop.toml"
    for design in (False, True):
        out = tmp_path / ("design" if design else "truth")
        args = [DFACS, "linearize", "-q", "-o", str(out), str(scenario)]
        done = subprocess.run(args + (["--design"] if design else []), capture_output=True,
                              text=True)
        assert done.returncode == 0, done.stderr
        lin = dfacs.linearize(scenario=scenario, design=design)
        written = np.load(out / "linear.npz")
        for key in written.files:
            assert np.array_equal(np.asarray(getattr(lin, key)), written[key]), key
    # The sensors are the outputs, with their names, in python-control.
    sys = lin.to_control(discrete=True)
    assert list(sys.output_labels) == list(lin.output_names)
    assert "r_M1_1" in sys.output_labels and len(sys.output_labels) < lin.A.shape[0]
    assert list(sys.input_labels) == list(lin.input_names)
    delays = int(lin.computation_delay) + int(np.sum(lin.output_delay))
    assert sys.nstates == lin.Ad_delayed.shape[0] >= lin.A.shape[0] + min(delays, 1)
