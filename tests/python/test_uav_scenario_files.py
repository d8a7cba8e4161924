"""UAV scenarios: every field inside its valid range, and scenario files that are refused with
the file and the field named (empty, no start/end, not UTF-8, lists for scalars)."""

from __future__ import annotations

import json
import math

import pytest

import scipy  # noqa: F401

from miso_cpp import uav  # noqa: E402
from miso_cpp.uav import paper_scenario  # noqa: E402


@pytest.mark.parametrize("changes, field", [
    (dict(death_penalty=-1.0), "death_penalty"),
    (dict(death_penalty=0.0), "death_penalty"),
    (dict(death_penalty=float("nan")), "death_penalty"),
    (dict(death_penalty="1e33"), "death_penalty"),
    (dict(graded_weight=-5.0), "graded_weight"),
    (dict(phi=-0.1), "phi"),
    (dict(phi=4.0), "phi"),
    (dict(n_nodes=10**9), "n_nodes"),
    (dict(n_samples=10**9), "n_samples"),
    (dict(dz_bounds=(-10.0, 50.0)), "dz_bounds"),
    (dict(map_size=(0.0, 200.0)), "map_size"),
    (dict(threat_plot_height=-1.0), "threat_plot_height"),
    (dict(peak_base="0"), "peak_base"),
    (dict(start=("0", "0", "20")), "start"),
    (dict(weights="0.4,0.4,0.2"), "weights"),
    (dict(peaks=[["60", 60.0, 50.0, 20.0]]), "peaks"),
    (dict(threats=[50.0, 140.0, 30.0]), "threats"),
    (dict(phi=[1.0]), "phi"),
    (dict(n_nodes=[2]), "n_nodes"),
    (dict(infeasible=["death"]), "infeasible"),
    (dict(name=["paper"]), "name"),
])
def test_every_field_out_of_range_is_refused_by_name(changes, field):
    with pytest.raises(ValueError, match=f"'{field}'"):
        paper_scenario(**changes)


def test_a_negative_penalty_cannot_make_an_infeasible_path_win():
    with pytest.raises(ValueError, match="'death_penalty'.*> 0"):
        paper_scenario(death_penalty=-1.0)
    assert paper_scenario(death_penalty=1e10).death_penalty == 1e10


def _write(tmp_path, name, content):
    p = tmp_path / name
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    return p


@pytest.mark.parametrize("name, content, field", [
    ("empty.toml", "", "start"),
    ("empty.json", "{}", "start"),
    ("noend.toml", "start = [0.0, 0.0, 20.0]\n", "end"),
    ("nostart.json", json.dumps({"end": [200.0, 200.0, 30.0], "n_nodes": 3}), "start"),
    ("format_only.json", json.dumps({"format": "miso_cpp.uav.scenario", "version": 1}), "start"),
])
def test_a_scenario_without_its_end_points_is_refused(tmp_path, name, content, field):
    path = _write(tmp_path, name, content)
    with pytest.raises(ValueError, match=f"{path.name}.*'{field}'"):
        uav.load_scenario(path)


def test_a_preset_alone_is_still_a_full_scenario(tmp_path):
    assert uav.load_scenario(_write(tmp_path, "p.toml", 'preset = "paper"\n')) == paper_scenario()
    full = tmp_path / "full.json"
    uav.save_scenario(paper_scenario(name="x", n_nodes=3), full)
    assert uav.load_scenario(full).n_nodes == 3


@pytest.mark.parametrize("name, content, field", [
    ("list_phi.toml", 'preset = "paper"\nphi = [1.0]\n', "phi"),
    ("list_nodes.toml", 'preset = "paper"\nn_nodes = [3]\n', "n_nodes"),
    ("list_penalty.json", json.dumps({"preset": "paper", "death_penalty": [1e33]}), "death_penalty"),
    ("list_name.toml", 'preset = "paper"\nname = ["a", "b"]\n', "name"),
    ("text_number.toml", 'preset = "paper"\ngraded_weight = "100"\n', "graded_weight"),
    ("neg_penalty.toml", 'preset = "paper"\ndeath_penalty = -1.0\n', "death_penalty"),
    ("nan_penalty.toml", 'preset = "paper"\ndeath_penalty = nan\n', "death_penalty"),
    ("table_start.toml", 'end = [200.0, 200.0, 30.0]\n[start]\nx = 0\n', "start"),
    ("list_preset.toml", 'preset = ["paper"]\n', "preset"),
])
def test_file_errors_name_the_file_and_the_field(tmp_path, name, content, field):
    path = _write(tmp_path, name, content)
    with pytest.raises(ValueError) as info:
        uav.load_scenario(path)
    msg = str(info.value)
    assert str(path) in msg and f"'{field}'" in msg


def test_a_file_that_is_not_utf8_is_named(tmp_path):
    path = _write(tmp_path, "latin1.toml", 'preset = "paper"\nname = "caf\xe9"\n'.encode("latin-1"))
    with pytest.raises(ValueError, match=r"latin1\.toml.*not UTF-8"):
        uav.load_scenario(path)
    bom16 = _write(tmp_path, "utf16.json", '{"preset": "paper"}'.encode("utf-16"))
    with pytest.raises(ValueError, match=r"utf16\.json.*not UTF-8"):
        uav.load_scenario(bom16)


def test_a_directory_or_unreadable_path_is_named(tmp_path):
    d = tmp_path / "dir.toml"
    d.mkdir()
    with pytest.raises(ValueError, match=r"dir\.toml.*cannot be read"):
        uav.load_scenario(d)


def test_cli_reports_scenario_file_errors_in_one_line(tmp_path, capsys):
    from miso_cpp.uav.cli import main

    for name, content in (("empty.toml", ""), ("bad.toml", b"\xff\xfe\x00"),
                          ("neg.toml", 'preset = "paper"\ndeath_penalty = -1.0\n')):
        path = _write(tmp_path, name, content)
        assert main(["--scenario", str(path), "--runs", "1", "--iters", "2"]) == 2
        err = capsys.readouterr().err
        assert str(path) in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_cli_out_is_checked_before_the_experiment(tmp_path, capsys, monkeypatch):
    import miso_cpp.__main__ as run_cli
    from miso_cpp.uav import cli

    ran = []
    real = run_cli.run_command
    monkeypatch.setattr(run_cli, "run_command", lambda *a, **k: ran.append(1) or real(*a, **k))
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    out = blocker / "results"
    assert cli.main(["--runs", "1", "--iters", "2", "--methods", "SO", "--out", str(out), "--no-plots", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert str(out) in err and "Traceback" not in err and not ran


def test_cli_keeps_finished_runs_when_interrupted(tmp_path, capsys, monkeypatch):
    from miso_cpp.experiments import runner
    from miso_cpp.uav import cli

    real = runner.run_task
    started = []

    def interrupted(*a, **k):
        # The fourth run is interrupted: the three finished ones are kept.
        started.append(1)
        if len(started) == 4:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(runner, "run_task", interrupted)
    out = tmp_path / "uav"
    assert cli.main(["--runs", "2", "--iters", "3", "--methods", "SO,GWO", "--out", str(out), "--no-plots",
                     "--quiet"]) == 130
    assert "runs.csv" in capsys.readouterr().err
    lines = (out / "runs.csv").read_text().splitlines()
    assert lines[0].startswith("algorithm,run,seed,best") and len(lines) == 1 + 3
    assert [ln.split(",")[0] for ln in lines[1:]] == ["SO", "SO", "GWO"]


def test_cli_runs_csv_written_as_runs_finish_equals_the_final_one(tmp_path, capsys):
    from miso_cpp.uav import cli

    out = tmp_path / "uav"
    assert cli.main(["--runs", "2", "--iters", "3", "--methods", "SO", "--out", str(out), "--no-plots", "--quiet"]) == 0
    text = (out / "runs.csv").read_text()
    assert len(text.splitlines()) == 3 and math.isfinite(float(text.splitlines()[1].split(",")[3]))


# The checks of miso-cpp run (the grid's), which this command is a preset of.
@pytest.mark.parametrize("argv, message", [
    (["--pop", str(10**11)], "pop_size must be an integer in [1, 1000000]"),
    (["--iters", str(10**30)], "max_iter must be an integer in [0, 1000000000000]"),
    (["--reference", "NOPE"], "unknown reference method 'NOPE'"),
    (["--methods", "SO,NOPE"], "unknown algorithm 'NOPE'"),
])
def test_cli_protocol_errors_before_any_run(argv, message, capsys):
    from miso_cpp.uav import cli

    assert cli.main(["--runs", "1", "--iters", "2", "--methods", "SO", "--quiet", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_grid_records_the_feasibility_of_the_returned_path(monkeypatch):
    """A death penalty below the feasible costs lets an infeasible path win: the grid's record
    says it is infeasible (from the path), not what the optimiser assumed of an unconstrained problem."""
    import pandas  # noqa: F401
    from miso_cpp.experiments import make_grid, runner

    cheap_death = uav.PathProblem(paper_scenario(death_penalty=1e-6))
    monkeypatch.setattr(runner, "make_problem", lambda key: (cheap_death, {}))
    rec = runner.run_task(make_grid(["SO"], "uav", runs=1, max_iter=5, pop_size=10)[0])
    assert rec["fun"] == 1e-6
    assert rec["feasible"] is False and rec["violation"] > 0
