"""demfat.run, sweep, kcal and check against the CLI."""

import re
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

import demfat
from conftest import ROOT, load_case


def cli_run(cli, case, out):
    subprocess.run([str(cli), "run", str(case), "--out", str(out), "--quiet"], cwd=ROOT, check=True)
    return out


def test_history_equals_the_cli_value_for_value(cli, tmp_path):
    case = ROOT / "cases" / "uncracked_plate.toml"
    cli_out = cli_run(cli, case, tmp_path / "cli")
    run = demfat.run(case, out=tmp_path / "py")
    expected = pd.read_csv(cli_out / "history.csv")
    assert len(expected) > 10
    pd.testing.assert_frame_equal(run.history, expected, check_exact=True)
    assert (tmp_path / "py" / "history.csv").read_bytes() == (cli_out / "history.csv").read_bytes()
    assert run.summary["stop_reason"] == "stiffness_ratio"
    assert run.history.attrs["units"]["reaction_n"] == "N"
    # Without out: the same table from a temporary folder.
    pd.testing.assert_frame_equal(demfat.run(case).history, expected, check_exact=True)


def test_a_dict_case_equals_its_toml_twin(tmp_path):
    path = ROOT / "cases" / "centre_crack_a0_10mm.toml"
    case = load_case(path)
    case["stop"]["crack_length"] = 0.014
    twin = tmp_path / "twin.toml"
    text = path.read_text().replace("crack_length = 0.030", "crack_length = 0.014")
    assert text != path.read_text()
    twin.write_text(text)
    from_dict = demfat.run(case)
    from_file = demfat.run(twin)
    assert len(from_dict.events) > 0
    pd.testing.assert_frame_equal(from_dict.history, from_file.history, check_exact=True)
    pd.testing.assert_frame_equal(from_dict.events, from_file.events, check_exact=True)


def bad_cases(cli, out):
    """(file, the CLI's exit-2 line less 'error: ') of every tests/bad case."""
    cases = []
    for path in sorted((ROOT / "tests" / "bad").glob("*.toml")):
        rel = path.relative_to(ROOT)
        p = subprocess.run([str(cli), "run", str(rel), "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
        if p.returncode == 2:
            line = p.stderr.strip().splitlines()[-1]
            assert line.startswith("error: ")
            cases.append((rel, line[len("error: "):]))
    return cases


def test_bad_cases_raise_value_error_with_the_cli_message(cli, monkeypatch, tmp_path):
    monkeypatch.chdir(ROOT)
    cases = bad_cases(cli, tmp_path / "bad")
    assert len(cases) >= 20
    for rel, message in cases:
        with pytest.raises(ValueError) as e:
            demfat.run(str(rel), out=tmp_path / "bad")
        assert str(e.value) == message, rel


def test_bad_dict_cases_name_the_key():
    case = load_case(ROOT / "cases" / "uncracked_plate.toml")
    case["damage"]["alpha"] = 1.0
    with pytest.raises(ValueError, match=r"^<dict>: key 'damage.alpha' = 1"):
        demfat.run(case)
    case["damage"]["alpha"] = None
    with pytest.raises(ValueError, match=r"^<dict>: a case is a dict of tables"):
        demfat.run(case)
    case["damage"]["alpha"] = -2.25
    case["damage"]["gamma"] = 1.0
    with pytest.raises(ValueError, match="gamma"):
        demfat.check(case)
    with pytest.raises(TypeError):
        demfat.run(42)


def test_progress_is_off_by_default_and_on_when_asked(capfd):
    demfat.run(ROOT / "cases" / "uncracked_plate.toml")
    assert capfd.readouterr().err == ""
    demfat.run(ROOT / "cases" / "uncracked_plate.toml", progress=True)
    err = capfd.readouterr().err
    assert re.search(r"cycle \d+/\d+ .* stiffness 0\.4\d+", err), err


INTERRUPTED = """
import sys, demfat
try:
    demfat.run(sys.argv[1], out=sys.argv[2])
except KeyboardInterrupt:
    print("KeyboardInterrupt")
    sys.exit(3)
print("finished")
"""


def test_ctrl_c_raises_keyboard_interrupt_and_keeps_the_outputs(tmp_path):
    case = load_case(ROOT / "cases" / "uncracked_plate.toml")
    case["geometry"]["diameter"] = 0.004
    case["solver"]["jump"] = False
    case["stop"]["stiffness_ratio"] = 0.2
    path = tmp_path / "case.toml"
    path.write_text(demfat.check(case))
    out = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-c", INTERRUPTED, str(path), str(out)], stdout=subprocess.PIPE, text=True)
    history = out / "history.csv"
    deadline = time.time() + 60
    while time.time() < deadline and (not history.exists() or history.read_text().count("\n") < 6):
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    stdout, _ = p.communicate(timeout=60)
    assert p.returncode == 3, stdout
    assert stdout.strip() == "KeyboardInterrupt"
    assert (out / "checkpoint.json").exists()
    rows = pd.read_csv(history)
    # The interrupted run resumes to the uninterrupted one's rows, bit for bit.
    resumed = demfat.run(path, out=out, resume=True)
    whole = demfat.run(path)
    assert 5 <= len(rows) < len(whole.history)
    pd.testing.assert_frame_equal(resumed.history, whole.history, check_exact=True)


def test_sweep_returns_sweep_csv(cli, tmp_path):
    case = ROOT / "cases" / "uncracked_plate.toml"
    amplitudes = [1.2e-4, 1.3e-4]
    table = demfat.sweep(case, {"loading.amplitude": amplitudes, "geometry.diameter": [0.004]}, out=tmp_path / "py")
    subprocess.run(
        [str(cli), "sweep", str(case), "--vary", "loading.amplitude=0.00012,0.00013", "--vary",
         "geometry.diameter=0.004", "--out", str(tmp_path / "cli")],
        cwd=ROOT, check=True, capture_output=True,
    )
    expected = pd.read_csv(tmp_path / "cli" / "sweep.csv")
    pd.testing.assert_frame_equal(table.drop(columns="folder"), expected, check_exact=True)
    assert list(table["loading.amplitude"]) == amplitudes
    for folder in table["folder"]:
        assert (tmp_path / "py" / folder / "history.csv").exists()
    assert table["life"].iloc[0] > table["life"].iloc[1]
    with pytest.raises(ValueError, match="loading.amplitud"):
        demfat.sweep(case, {"loading.amplitud": [1e-4]})


def test_kcal_returns_kcal_csv(cli, tmp_path):
    case = load_case(ROOT / "cases" / "centre_crack_a0_10mm.toml")
    case["geometry"]["diameter"] = 0.004
    table = demfat.kcal(case)
    twin = tmp_path / "twin.toml"
    twin.write_text(demfat.check(case))
    subprocess.run([str(cli), "kcal", str(twin), "--out", str(tmp_path / "cli")], check=True, capture_output=True)
    expected = pd.read_csv(tmp_path / "cli" / "kcal.csv")
    assert list(expected.columns[:3]) == ["a", "k_lattice", "k_tada"] and len(expected) >= 5
    pd.testing.assert_frame_equal(table, expected, check_exact=True)
