"""pancat.simulate against `pancat simulate --json` and `--history`."""

import csv
import json

import numpy as np
import pytest

import pancat
from conftest import assert_same

BASELINE = "studies/systems/baseline.json"


@pytest.fixture(autouse=True)
def _in_root(monkeypatch, root):
    monkeypatch.chdir(root)


@pytest.mark.parametrize(
    "system,speed",
    [
        ("baseline.json", 170),
        ("baseline.json", None),
        ("aluminium.json", None),
        ("ideal.json", None),
        ("active.json", None),
        ("active-improved.json", None),
        ("lqr-full-state.json", None),
        ("baseline-two-pantographs.json", None),
    ],
)
def test_summary_is_the_cli_json(cli, system, speed):
    path = f"studies/systems/{system}"
    args = ["simulate", path, "--json"] + (["--speed", speed] if speed else [])
    expected = cli(*args)
    got = pancat.simulate(path, speed_kmh=speed, history=False)
    assert got.history is None
    assert_same(got.summary, expected)


def test_acceptance_delta_f_at_170(cli):
    got = pancat.simulate(BASELINE, speed_kmh=170).summary
    expected = cli("simulate", BASELINE, "--speed", 170, "--json")
    assert got["pantographs"][0]["delta_f"] == expected["pantographs"][0]["delta_f"]
    assert got["pantographs"][0]["delta_f"] == pytest.approx(133.3, abs=0.05)


def test_history_arrays_match_the_cli_csv(cli, tmp_path):
    out = tmp_path / "h.csv"
    cli("simulate", BASELINE, "--history", out, json_out=False)
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    sim = pancat.simulate(BASELINE)
    assert len(sim.history) == 1
    h = sim.history[0]
    assert list(h) == pancat.history_columns() == list(rows[0].keys())
    n = len(rows)
    for name, values in h.items():
        assert isinstance(values, np.ndarray)
        assert values.dtype == np.float64 and values.shape == (n,)
        csv_values = np.array([float(r[name]) for r in rows])
        # The CSV rounds to 6 or 9 decimals.
        np.testing.assert_allclose(values, csv_values, rtol=0, atol=1e-6)
    # ΔF of the summary is the range of the contact force in the window.
    m = sim.summary["pantographs"][0]
    lo, hi = m["window"]
    w = (h["t_s"] >= lo - 1e-12) & (h["t_s"] <= hi + 1e-12)
    assert h["f_contact_N"][w].max() - h["f_contact_N"][w].min() == pytest.approx(m["delta_f"], rel=1e-9)


def test_history_every_and_two_pantographs():
    sim = pancat.simulate("studies/systems/baseline-two-pantographs.json", history_every=10)
    assert len(sim.history) == 2
    for p, h in enumerate(sim.history):
        assert np.all(h["pantograph"] == p)
        assert np.all(np.diff(h["t_s"]) > 0)


def test_dict_and_json_string_inputs_give_the_same(root):
    spec = json.loads((root / BASELINE).read_text())
    spec["duration"] = 1.0
    a = pancat.simulate(spec, history=False).summary
    b = pancat.simulate(json.dumps(spec), history=False).summary
    assert a == b
    assert a["steps"] == 1000


def test_bad_field_raises_value_error_with_pancats_message(root):
    spec = json.loads((root / BASELINE).read_text())
    spec["pantographs"][0]["head_mass"] = -2
    with pytest.raises(ValueError, match=r"^pantographs\[0\]\.head_mass: must be > 0, got -2$"):
        pancat.simulate(spec)


def test_bad_file_names_the_file(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text('{"catenary": {}}')
    with pytest.raises(ValueError, match=r"bad\.json: "):
        pancat.simulate(p)
    with pytest.raises(FileNotFoundError):
        pancat.simulate(tmp_path / "missing.json")
    with pytest.raises(TypeError):
        pancat.simulate(42)
    with pytest.raises(ValueError, match="history_every"):
        pancat.simulate(BASELINE, history_every=0)


def test_gil_is_released_while_simulating(root):
    import threading
    import time

    spec = json.loads((root / BASELINE).read_text())
    spec["catenary"]["sine_terms"] = 100
    spec["duration"] = 300.0
    text = json.dumps(spec)
    # The main thread's loop rate on its own.
    count, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < 0.05:
        count += 1
    rate = count / (time.perf_counter() - t0)
    done = threading.Event()

    def work():
        pancat.simulate(text, history=False)
        done.set()

    t = threading.Thread(target=work)
    count, t0 = 0, time.perf_counter()
    t.start()
    while not done.is_set():
        count += 1
    elapsed = time.perf_counter() - t0
    t.join()
    # Holding the GIL, the run would leave this thread at most one switch
    # interval (5 ms) of the run's time; released, it keeps a good share.
    assert elapsed > 0.05, "the run was too short to tell"
    assert count > 0.1 * rate * elapsed


def test_sweep_gives_each_variants_metrics_as_simulate():
    variants = [{"pantographs[0].head_damping": d} for d in (50.0, 90.0, 130.0, 170.0, 210.0)]
    out = pancat.sweep(BASELINE, variants, speed_kmh=185)
    assert len(out) == len(variants)
    for v, s in zip(variants, out):
        alone = pancat.simulate(BASELINE, speed_kmh=185, history=False, overrides=v).summary
        assert s["status"] == alone["status"] == "completed"
        for key in ("delta_f", "max_force", "min_force", "std_force", "separations"):
            assert s["pantographs"][0][key] == alone["pantographs"][0][key], key


def test_sweep_records_a_rejected_variant_and_goes_on():
    out = pancat.sweep(BASELINE, [{"pantographs[0].head_mass": -1.0}, {}])
    assert "head_mass" in out[0]["error"]
    assert out[1]["status"] == "completed"


def test_sweep_rejects_a_variant_that_is_not_a_dict():
    with pytest.raises(TypeError, match=r"variants\[0\]"):
        pancat.sweep(BASELINE, [[("pantographs[0].head_mass", 1.0)]])
