"""The figures: the same numbers by the fast paths, the same files from any number of drawing processes,
a progress line per figure kind, the ECDF axis where its data starts, and rank colours told apart."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

pytest.importorskip("pandas")
pytest.importorskip("matplotlib")

from matplotlib.colors import to_rgb  # noqa: E402

from miso_cpp.experiments import ResultStore, make_grid, plots, run_grid  # noqa: E402
from miso_cpp.experiments.reproduce import FIGURE_KINDS, write_figures  # noqa: E402


def _reference_band(Y):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return (np.nanmedian(Y, axis=0),) + tuple(np.nanpercentile(Y, [25, 75], axis=0))


@pytest.mark.parametrize("seed", range(6))
def test_median_band_is_numpys_nan_median_and_quartiles_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    Y = rng.standard_normal((int(rng.integers(1, 31)), 301)) * 10.0 ** float(rng.integers(-3, 6))
    Y[:, :2] = np.nan  # no best before the first iteration
    Y[rng.random(Y.shape) < 0.03] = np.nan  # a few runs without a value here and there
    Y[:, 7] = np.nan
    for ours, ref in zip(plots._median_band(Y), _reference_band(Y)):
        assert np.array_equal(ours, ref, equal_nan=True)


def test_drawn_points_leave_out_only_points_inside_flat_stretches():
    rng = np.random.default_rng(3)
    steps = np.minimum.accumulate(np.repeat(rng.random(40), rng.integers(1, 30, 40)))[:400]
    other = np.minimum.accumulate(np.repeat(rng.random(25), 20))[:400]
    other[:3] = np.nan
    curves = (steps, other)
    marked = np.arange(0, steps.size, 97)
    keep = plots.drawn_points(curves, marked)
    assert keep.size < steps.size / 2  # best-so-far curves are mostly flat
    assert set(marked) <= set(keep) and keep[0] == 0 and keep[-1] == steps.size - 1
    # Every point left out lies on the segment between the kept neighbours, in each curve.
    t = np.arange(steps.size)
    for c in curves:
        ok = np.isfinite(c[keep])
        rebuilt = np.interp(t, keep[ok], c[keep][ok])
        finite = np.isfinite(c)
        assert np.array_equal(rebuilt[finite], c[finite])
        assert np.all(np.isin(np.flatnonzero(~finite), keep))  # the gaps stay where they are


@pytest.fixture(scope="module")
def small_store(tmp_path_factory):
    db = tmp_path_factory.mktemp("figs") / "runs.sqlite"
    tasks = make_grid(["SO", "MISO", "DSO", "GWO"], ["cec2022:F1,F2,F6:10", "engineering:welded_beam"], runs=2,
                      pop_size=10, max_iter=15, record_diagnostics=True)
    run_grid(tasks, str(db), executor="serial", progress=False)
    return db


def test_the_files_are_the_same_drawn_in_one_or_two_processes(small_store, tmp_path):
    lines: dict[int, list[str]] = {1: [], 2: []}
    with ResultStore(small_store, readonly=True) as store:
        df = store.runs()
        files = {w: write_figures(store, df, tmp_path / f"w{w}", ("png",), log=lines[w].append, workers=w)
                 for w in (1, 2)}
    names = {w: [p.name for p in files[w]] for w in files}
    assert names[1] == names[2] and "convergence_cec2022_d_10.png" in names[1]
    for a, b in zip(files[1], files[2]):
        assert a.read_bytes() == b.read_bytes(), a.name
    # A line per figure kind, in the order of the kinds, saying what was drawn or why nothing was.
    for w in lines:
        assert len(lines[w]) == len(FIGURE_KINDS)
        assert [line.split(":")[0] for line in lines[w]] == [f"figures {i}/{len(FIGURE_KINDS)} {k}"
                                                             for i, k in enumerate(FIGURE_KINDS, 1)]
    assert any("sankey: none apply" in s for s in lines[1])
    assert any(s.startswith("figures 1/") and "files" in s for s in lines[1])


def test_write_figures_refuses_an_unknown_kind_before_drawing(small_store, tmp_path):
    with ResultStore(small_store, readonly=True) as store:
        with pytest.raises(ValueError, match="unknown figure kind 'boxes'"):
            write_figures(store, store.runs(), tmp_path, ("png",), kinds=["convergence", "boxes"])
        with pytest.raises(ValueError, match="workers must be >= 1"):
            write_figures(store, store.runs(), tmp_path, ("png",), workers=0)
    assert not any(tmp_path.iterdir())


def test_ecdf_axis_starts_at_the_first_stored_evaluation(small_store):
    with ResultStore(small_store, readonly=True) as store:
        df = store.runs()
        cec = df[df["suite"] == "cec2022"]
        fig = plots.ecdf_targets(store, cec)
        first = min(store.curve(int(r))[0][0] for r in cec["id"])
    lo, hi = fig.axes[0].get_xlim()
    assert lo == pytest.approx(first / 10)  # evaluations / D: the initial population, not 1 evaluation
    assert lo > 0.1


def _distance(a, b):
    return float(np.linalg.norm(np.subtract(to_rgb(a), to_rgb(b))))


def test_top_ranks_have_colours_that_can_be_told_apart():
    colours = plots.rank_colors(12)
    assert len(colours) == 12
    top = colours[:3]
    assert min(_distance(a, b) for i, a in enumerate(top) for b in top[i + 1:]) > 0.25  # viridis gave 0.1
    # The later ranks are greys, darker first, none equal to a top colour.
    assert all(c not in top for c in colours[3:])
    assert plots.rank_colors(2) == list(plots.TOP_RANK_COLORS[:2])


def test_friedman_bars_use_the_rank_colours(small_store):
    with ResultStore(small_store, readonly=True) as store:
        df = store.runs()
    fig = plots.friedman_bars(df[df["suite"] == "cec2022"])
    handles, labels = fig.axes[0].get_legend_handles_labels()
    assert labels[:2] == ["rank 1", "rank 2"]
    first = [to_rgb(h.patches[0].get_facecolor()) for h in handles[:2]]
    assert first[0] == to_rgb(plots.TOP_RANK_COLORS[0]) and first[1] == to_rgb(plots.TOP_RANK_COLORS[1])
