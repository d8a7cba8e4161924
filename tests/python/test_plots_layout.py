"""The figures' one-pass layout (everything drawn inside the canvas, log axes with a few plain labels),
the formats written by default, the files of each figure kind, and a drawing pool that leaves no
process behind, on Ctrl-C too."""

from __future__ import annotations

import multiprocessing
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("pandas")
pytest.importorskip("matplotlib")

from miso_cpp.__main__ import build_parser  # noqa: E402
from miso_cpp.experiments import ResultStore, make_grid, plots, run_grid  # noqa: E402
from miso_cpp.experiments.reproduce import FIGURE_KINDS, write_figures  # noqa: E402

PYTHON_DIR = Path(plots.__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def store_path(tmp_path_factory):
    db = tmp_path_factory.mktemp("layout") / "runs.sqlite"
    tasks = make_grid(["SO", "MISO", "DSO", "GWO"], ["cec2022:F1,F2,F6,F7,F9:10", "engineering:welded_beam"],
                      runs=3, pop_size=10, max_iter=20, record_diagnostics=True)
    run_grid(tasks, str(db), executor="serial", progress=False)
    return db


@pytest.fixture(scope="module")
def runs(store_path):
    with ResultStore(store_path, readonly=True) as store:
        yield store, store.runs()


def _inside_canvas(fig, tolerance=0.02):
    """The box of everything drawn lies inside the figure (in inches): nothing is cut off, with no
    tight box to crop to."""
    fig.draw_without_rendering()
    box = fig.get_tightbbox(fig.canvas.get_renderer())
    width, height = fig.get_size_inches()
    return (box.x0 >= -tolerance and box.y0 >= -tolerance and box.x1 <= width + tolerance
            and box.y1 <= height + tolerance), (box.bounds, (width, height))


def _figures(store, df):
    cec = df[df["suite"] == "cec2022"]
    yield "convergence", plots.convergence(store, cec)
    yield "convergence (2 panels)", plots.convergence(store, cec, cec["problem"].unique()[:2])
    yield "box", plots.boxplots(cec)
    yield "friedman", plots.friedman_bars(cec)
    yield "exploration", plots.exploration(store, cec)
    yield "diversity", plots.diversity(store, cec)
    yield "radar", plots.radar(cec)
    yield "convergence_evaluations", plots.convergence_evaluations(store, cec)
    yield "ecdf", plots.ecdf_targets(store, cec)


def test_every_figure_is_drawn_inside_its_canvas(runs):
    import matplotlib.pyplot as plt

    store, df = runs
    for name, fig in _figures(store, df):
        ok, detail = _inside_canvas(fig)
        plt.close(fig)
        assert ok, (name, detail)


def _title_clashes(fig):
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    top = fig._suptitle.get_window_extent(renderer)
    return [ax.get_title() for ax in fig.axes  # the figure's title above every panel's, not beside them
            if ax.get_visible() and ax.get_title() and top.y0 < ax.title.get_window_extent(renderer).y1]


def test_the_figure_title_is_above_every_panel_title(runs):
    import matplotlib.pyplot as plt

    store, df = runs
    for name, fig in _figures(store, df):
        if fig._suptitle is not None:
            assert not _title_clashes(fig), name
        plt.close(fig)
    for n in (1, 4, 30, 60):  # the grids of the paper's suites are up to 8 rows of panels
        fig, axes = plots._grid(n)
        for i, ax in enumerate(axes):
            ax.set_title(f"panel {i}", fontsize=10, y=1.0)
        fig.suptitle("A title", fontsize=12)
        rows, cols = axes[0].get_subplotspec().get_gridspec().get_geometry()
        plots.place(fig, rows, cols)
        assert not _title_clashes(fig), n
        plt.close(fig)


def test_log_axes_have_a_few_plain_decade_labels(runs):
    import matplotlib.pyplot as plt

    store, df = runs
    fig = plots.convergence_evaluations(store, df[df["suite"] == "cec2022"])
    fig.draw_without_rendering()
    for ax in [a for a in fig.axes if a.get_visible()]:
        for axis in (ax.xaxis, ax.yaxis):
            assert axis.get_scale() == "log"
            lo, hi = axis.get_view_interval()
            labels = [t.get_text() for t in axis.get_majorticklabels()
                      if t.get_visible() and t.get_text() and lo <= t.get_position()[axis is ax.yaxis] <= hi]
            assert len(labels) <= 6 and (labels or axis is ax.xaxis), labels  # x: on the lowest panels
            assert all("$" not in s and s.startswith("10") for s in labels), labels  # no mathtext
            assert not any(t.get_text() for t in axis.get_minorticklabels())
    plt.close(fig)
    assert plots._decade_label(1e-8) == "10⁻⁸" and plots._decade_label(1000.0) == "10³"
    assert plots._decade_label(3e4) == "" and plots._decade_label(0.0) == ""


def test_place_refuses_a_figure_without_room_for_its_panels():
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(2.0, 2.0))
    with pytest.raises(ValueError, match="no room for 2 x 3 panels"):
        plots.place(fig, 2, 3)
    plt.close(fig)


def test_png_is_the_default_format_everywhere():
    assert plots.FORMATS == ("png",)
    parser = build_parser()
    assert parser.parse_args(["plot"]).format == "png"
    assert parser.parse_args(["reproduce", "--quick"]).format == "png"


def test_each_kind_writes_its_files_png_by_default_pdf_on_request(runs, tmp_path):
    store, df = runs
    lines: list[str] = []
    files = write_figures(store, df, tmp_path / "png", log=lines.append, workers=1)
    expected = {
        "convergence": ["convergence_cec2022_d_10", "convergence_applications"],
        "box": ["box_cec2022_d_10", "box_applications"],
        "friedman": ["friedman_bars"],
        "sankey": [],  # one dimension: no flow across dimensions
        "radar": [],  # one application problem: no radar
        "exploration": ["exploration_cec2022_d_10"],
        "diversity": ["diversity_cec2022_d_10"],
        "ablation": ["ablation_cec2022_d_10"],  # SO, DSO and MISO are ablation variants
        "qualitative": ["qualitative_2d"],
    }
    assert list(expected) == list(FIGURE_KINDS)
    assert [p.name for p in files] == [f"{n}.png" for k in FIGURE_KINDS for n in expected[k]]
    assert sorted(p.name for p in (tmp_path / "png").iterdir()) == sorted(p.name for p in files)
    for kind, line in zip(FIGURE_KINDS, lines):
        assert (f"{len(expected[kind])} files" in line) if expected[kind] else ("none apply" in line), line
    both = write_figures(store, df, tmp_path / "both", ("png", "pdf"), kinds=["box"], workers=1)
    assert [p.name for p in both] == [f"{n}.{f}" for n in expected["box"] for f in ("png", "pdf")]
    assert all(p.read_bytes().startswith(b"%PDF") for p in both if p.suffix == ".pdf")


def test_the_drawing_pool_orders_every_figure_kind():
    from miso_cpp.experiments import reproduce

    assert sorted(reproduce._DRAW_ORDER) == sorted(FIGURE_KINDS)
    assert sorted(reproduce._DRAW_ORDER.values()) == list(range(len(FIGURE_KINDS)))


def test_the_pool_yields_the_figures_in_job_order_whatever_order_they_are_drawn_in(runs, tmp_path):
    store, df = runs
    serial = write_figures(store, df, tmp_path / "one", workers=1)
    pooled = write_figures(store, df, tmp_path / "two", workers=2)
    assert [p.name for p in pooled] == [p.name for p in serial]


def test_diagnostic_groups_limit_the_exploration_and_diversity_figures(runs, tmp_path):
    store, df = runs
    kinds = ["convergence", "exploration", "diversity"]
    other = write_figures(store, df, tmp_path / "other", kinds=kinds, workers=1, diagnostic_groups=["cec2017 D=30"])
    assert [p.name for p in other] == ["convergence_cec2022_d_10.png", "convergence_applications.png"]
    own = write_figures(store, df, tmp_path / "own", kinds=kinds, workers=1, diagnostic_groups=["cec2022 D=10"])
    assert [p.name for p in own] == [p.name for p in other] + ["exploration_cec2022_d_10.png", "diversity_cec2022_d_10.png"]


def test_the_full_plan_draws_the_diagnostics_where_the_paper_does():
    from miso_cpp.experiments.reproduce import full_plan

    plan = full_plan()
    if plan.missing:
        pytest.skip(f"this build lacks {', '.join(plan.missing)}")
    assert plan.diagnostic_groups == ["cec2017 D=30", "cec2022 D=20"]  # Figs. 5 and 6


def _children() -> list[int]:
    me = os.getpid()
    out = []
    for task in Path(f"/proc/{me}/task").iterdir():
        text = (task / "children").read_text().split() if (task / "children").exists() else []
        out += [int(p) for p in text]
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux") or "fork" not in multiprocessing.get_all_start_methods(),
                    reason="the drawing pool forks (Linux)")
def test_the_drawing_pool_leaves_no_process_behind(runs, tmp_path):
    store, df = runs
    before = set(_children())
    files = write_figures(store, df, tmp_path, kinds=["convergence", "box", "diversity"], workers=2)
    assert len(files) == 5
    assert not multiprocessing.active_children()
    assert set(_children()) <= before


def _processes_with(text: str) -> list[int]:
    found = []
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit():
            try:
                if text.encode() in (proc / "cmdline").read_bytes():
                    found.append(int(proc.name))
            except OSError:
                pass
    return found


@pytest.mark.skipif(not sys.platform.startswith("linux") or "fork" not in multiprocessing.get_all_start_methods(),
                    reason="the drawing pool forks (Linux)")
def test_ctrl_c_stops_plot_and_its_drawing_processes(store_path, tmp_path):
    out = tmp_path / "interrupted_figures"
    env = dict(os.environ, PYTHONPATH=str(PYTHON_DIR) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "miso_cpp", "plot", "--db", str(store_path), "--out", str(out),
                             "--workers", "2"], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        # Interrupted once drawing has begun: the first figure kind reported, or its first file written.
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if out.exists() and any(out.iterdir()):
                break
            time.sleep(0.05)
        if proc.poll() is not None:
            pytest.skip("plot finished before it could be interrupted")
        proc.send_signal(signal.SIGINT)
        output, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode != 0, output
    assert "Traceback" not in output, output
    gone = time.monotonic() + 10
    while _processes_with(str(out)) and time.monotonic() < gone:
        time.sleep(0.1)
    assert not _processes_with(str(out))
