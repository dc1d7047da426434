"""dfacs.campaign on a dask.distributed LocalCluster of worker processes,
each task the in-process binding: the same runs, bit for bit, and the same
summary, byte for byte, as `dfacs campaign run` of the same campaign file
(the command line built with the same target features)."""

import json
import os
import pathlib
import subprocess

import pytest

import dfacs

ROOT = pathlib.Path(__file__).resolve().parents[2]
DFACS = os.environ.get("DFACS_BIN", str(ROOT / "target/release/dfacs"))

if os.environ.get("CI") == "true":
    # Under CI a missing Dask is a failure, never a skip.
    import distributed
else:
    distributed = pytest.importorskip("distributed")


def campaign_file(folder, runs):
    """The shipped one-hour campaign with `runs` runs, its scenario found
    from the repository."""
    text = (ROOT / "campaigns/taiji-closed-loop-hour.toml").read_text()
    scenario = ROOT / "scenarios/taiji-closed-loop.toml"
    text = text.replace("runs = 200", f"runs = {runs}").replace(
        'scenario = "../scenarios/taiji-closed-loop.toml"', f"scenario = {json.dumps(str(scenario))}"
    )
    path = folder / "campaign.toml"
    path.write_text(text)
    return path


def folder_files(folder):
    names = sorted(f"runs/{p.name}" for p in (folder / "runs").iterdir())
    return {n: (folder / n).read_bytes() for n in names + ["summary.csv", "campaign.json"]}


def test_dask_flies_the_command_lines_runs(tmp_path):
    runs = int(os.environ.get("DFACS_CAMPAIGN_RUNS", "20"))
    path = campaign_file(tmp_path, runs)
    cli = tmp_path / "cli"
    subprocess.run([DFACS, "campaign", "run", str(path), "-q", "-o", str(cli)], check=True)
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    try:
        with distributed.Client(cluster) as client:
            summary = dfacs.campaign(path, tmp_path / "dask", client=client)
            # Each run ran in a worker process, not here.
            assert len(client.scheduler_info()["workers"]) == 2
    finally:
        cluster.close()
    assert summary["pass_rate"]["runs"] == runs
    want, got = folder_files(cli), folder_files(tmp_path / "dask")
    assert list(want) == list(got)
    for name in want:
        assert want[name] == got[name], f"{name} differs between the CLI and Dask"
    # One run in this process, from its index alone.
    worst = summary["worst_runs"][0]["index"]
    again = dfacs.campaign_run(path, worst)
    on_file = json.loads((cli / f"runs/{worst:06d}.json").read_text())
    assert again == on_file


def test_a_bad_index_or_folder_is_a_value_error(tmp_path):
    path = campaign_file(tmp_path, 3)
    with pytest.raises(ValueError, match="the campaign has runs 0 to 2"):
        dfacs.campaign_run(path, 3)
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="but no campaign"):
        dfacs.campaign(path, tmp_path / "taken", client=object())


def test_ctrl_c_stops_a_campaign_run_promptly(tmp_path):
    """Rule 1: Ctrl-C stops `campaign_run` after the step that is running
    (the run library's stop flag, as `simulate`) and raises
    KeyboardInterrupt, where it went on to the run's end and then threw the
    result away."""
    import signal
    import sys
    import time

    # Ten days of the closed loop: far longer than the bound below.
    path = campaign_file(tmp_path, 1)
    path.write_text(path.read_text().replace("span = 3600.0", "span = 864000.0"))
    code = (
        # SIGINT may be inherited as ignored (a CI script started with &):
        # the child takes Python's own handler, as an interactive one has.
        "import dfacs, signal, sys\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "print('running', flush=True)\n"
        "try:\n"
        f"    dfacs.campaign_run({str(path)!r}, 0)\n"
        "except KeyboardInterrupt as e:\n"
        "    print('stopped:', e, flush=True)\n"
        "    sys.exit(3)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "running"
        time.sleep(3.0)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, _ = child.communicate(timeout=60)
        waited = time.monotonic() - sent
    finally:
        child.kill()
    assert child.returncode == 3, out
    assert out == "stopped: run 0 was interrupted\n", out
    # The watcher asks every 50 ms; the step that is running then ends.
    assert waited < 10.0, f"{waited:.1f} s after Ctrl-C"
