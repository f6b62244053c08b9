"""pancat.optimize and pancat.run_study against `pancat optimize` and
`pancat run`, and their keyboard interrupts."""

import _thread
import json
import signal
import threading
import time

import pytest

import pancat
from conftest import assert_same, drop_keys


@pytest.fixture
def small_spec(root):
    return {
        "name": "head damping at 170 km/h",
        "system": str(root / "studies/systems/baseline.json"),
        "variables": [{"path": "pantographs[0].head_damping", "lower": 50, "upper": 400, "initial": 130}],
        "speeds": [170],
        "method": {"grid": {"points": 5}},
    }


def test_optimize_matches_the_cli(cli, small_spec, tmp_path):
    path = tmp_path / "opt.json"
    path.write_text(json.dumps(small_spec))
    expected = cli("optimize", path, "--json", "-q")
    got = pancat.optimize(path)
    assert_same(drop_keys(got["report"], {"elapsed_s", "simulations_per_second"}), drop_keys(expected, {"elapsed_s", "simulations_per_second"}))
    again = pancat.optimize(small_spec, threads=1)
    assert_same(drop_keys(again["report"], {"elapsed_s", "simulations_per_second"}), drop_keys(expected, {"elapsed_s", "simulations_per_second"}))
    best = got["best_system"]
    # The best system runs, and gives the best cost found (ΔF at one speed).
    rerun = pancat.simulate(best, history=False).summary["pantographs"][0]["delta_f"]
    assert rerun == pytest.approx(got["report"]["best"]["cost"], rel=1e-12)


def test_optimize_errors(small_spec):
    small_spec["variables"][0]["lower"] = 500
    with pytest.raises(ValueError, match=r"variables\[0\]"):
        pancat.optimize(small_spec)
    with pytest.raises(ValueError, match="threads"):
        pancat.optimize(small_spec, threads=0)


def test_run_study_matches_the_cli(cli, root, tmp_path):
    study = root / "studies/01-baseline-speed.json"
    cli("run", study, "--results", tmp_path / "cli", "--no-figures", "--fresh", json_out=False)
    expected = json.loads((tmp_path / "cli/01-baseline-speed/table.json").read_text())
    run = pancat.run_study(study, results=tmp_path / "py", figures=False, fresh=True)
    assert run["complete"] and run["points"] == 3 and run["failed"] == 0
    assert_same(run["table"], expected)
    assert json.loads((tmp_path / "py/01-baseline-speed/table.json").read_text()) == run["table"]
    again = pancat.run_study(study, results=tmp_path / "py", figures=False)
    assert again["reused"] == 3 and again["computed"] == 0


def test_run_study_errors(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"title": 1}')
    with pytest.raises(ValueError, match="bad.json"):
        pancat.run_study(bad, results=tmp_path / "out")
    with pytest.raises(OSError):
        pancat.run_study(tmp_path / "missing.json", results=tmp_path / "out")


def interrupt_after(seconds):
    t = threading.Timer(seconds, _thread.interrupt_main)
    t.start()
    return t


@pytest.fixture
def ctrl_c_raises():
    """Ctrl-C raises KeyboardInterrupt during the test even where the test
    command was started with SIGINT ignored (a background job of a
    non-interactive shell, nohup): Python then installs no handler, and
    `_thread.interrupt_main` does nothing."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def test_keyboard_interrupt_stops_an_optimisation(small_spec, tmp_path, ctrl_c_raises):
    system = json.loads(open(small_spec["system"]).read())
    system["duration"] = 300.0
    (tmp_path / "long.json").write_text(json.dumps(system))
    small_spec["system"] = str(tmp_path / "long.json")
    small_spec["variables"].append({"path": "pantographs[0].head_stiffness", "lower": 3000, "upper": 12000, "initial": 7000})
    small_spec["method"] = {"grid": {"points": 40}}  # 1600 points
    t0 = time.perf_counter()
    interrupt_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        pancat.optimize(small_spec)
    elapsed = time.perf_counter() - t0
    # Uninterrupted it takes about a minute (2026-12: some 23 runs of 300 s
    # a second on two cores); it stops within a batch of points.
    assert elapsed < 5.0
    # The module still works afterwards.
    assert pancat.simulate(small_spec["system"], history=False).summary["status"] == "completed"


def test_keyboard_interrupt_stops_a_study(root, tmp_path, ctrl_c_raises):
    study = {
        "title": "many long runs",
        "source": "test",
        "description": "interrupted",
        "base": str(root / "studies/systems/baseline.json"),
        "axes": [
            {"name": "speed", "unit": "km/h", "path": "speed_kmh", "values": list(range(100, 180, 2))},
            {"name": "duration", "unit": "s", "path": "duration", "values": [400.0, 410.0, 420.0, 430.0]},
        ],
        "analysis": {"kind": "time"},
        "columns": [{"label": "ΔF (N)", "output": "delta_f", "digits": 1}],
    }
    path = tmp_path / "long.json"
    path.write_text(json.dumps(study))
    t0 = time.perf_counter()
    interrupt_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        pancat.run_study(path, results=tmp_path / "out", figures=False)
    # Uninterrupted its 160 points take some 10 s on two cores (2026-12).
    assert time.perf_counter() - t0 < 5.0
    assert not (tmp_path / "out/long/table.json").exists()
