"""CEC2017 / CEC2022 through the Python bindings: official values, errors, data checksums,
and that minimize() runs the problems without a Python call per evaluation."""

from __future__ import annotations

import csv
import hashlib
import platform
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

import miso_cpp
from miso_cpp import _core, cec
from reference_data import REFERENCE, cec_points

REF = REFERENCE / "cec"
DATA = Path(cec.cec_data_dir())


@pytest.fixture(scope="module")
def reference():
    values = defaultdict(dict)
    with open(REF / "values.csv", newline="") as fh:
        for r in csv.DictReader(fh):
            values[(r["suite"], int(r["func"]), int(r["dim"]))][int(r["point_id"])] = float(r["f"])
    points = cec_points()
    return values, points


def make(suite, func, dim):
    return miso_cpp.cec2017(func, dim) if suite == "cec2017" else miso_cpp.cec2022(func, dim)


def assert_close(got, want):
    got, want = np.asarray(got), np.asarray(want)
    small = np.abs(want) < 1
    np.testing.assert_allclose(got[~small], want[~small], rtol=1e-10, atol=0)
    np.testing.assert_allclose(got[small], want[small], rtol=0, atol=1e-8)


def test_every_reference_value(reference):
    values, points = reference
    assert len(values) == 190
    n = 0
    for (suite, func, dim), by_id in values.items():
        p = make(suite, func, dim)
        X = points[f"{suite}_f{func}_d{dim}"]
        want = np.array([by_id[i] for i in range(len(X))])
        batch = p(X)
        assert batch.shape == (len(X),)
        assert_close(batch, want)
        assert_close(p.evaluate_batch(X), want)
        single = np.array([p(x) for x in X])
        np.testing.assert_allclose(batch, single, rtol=1e-12, atol=1e-12)
        n += len(X)
    assert n == 1140


def test_problem_attributes():
    p = miso_cpp.cec2017(5, 30)
    assert p.dim == 30 and p.name == "CEC2017-F5-D30" and p.optimum == 500.0
    np.testing.assert_array_equal(p.lower, -100.0 * np.ones(30))
    np.testing.assert_array_equal(p.upper, 100.0 * np.ones(30))
    assert isinstance(p(p.shift), float) and p(p.shift) == 500.0
    assert isinstance(p, miso_cpp._core.Problem)
    q = miso_cpp.cec2022(12, 20)
    assert q.optimum == 2700.0 and q.name == "CEC2022-F12-D20"
    f9 = miso_cpp.cec2017(9, 10)
    assert f9(f9.shift) - 900.0 == pytest.approx(1.4426, abs=1e-4)  # documented quirk
    assert f9(f9.optimum_x) == pytest.approx(900.0, abs=1e-9)
    assert len(cec.cec_available(2017)) == 157 and len(cec.cec_available("cec2022")) == 33
    assert (11, 20) not in cec.cec_available(2017) and (20, 20) in cec.cec_available(2017)


@pytest.mark.parametrize(
    "factory, func, dim, text",
    [
        (miso_cpp.cec2017, 0, 10, "1..30, got 0"),
        (miso_cpp.cec2017, 31, 10, "1..30, got 31"),
        (miso_cpp.cec2017, 1, 5, "one of 2, 10, 20, 30, 50, 100, got 5"),
        (miso_cpp.cec2017, 11, 20, "exists for D = 10, 30, 50, 100"),
        (miso_cpp.cec2017, 29, 2, "F29 is not defined at D=2"),
        (miso_cpp.cec2022, 13, 10, "1..12, got 13"),
        (miso_cpp.cec2022, 6, 2, "F6 is not defined at D=2"),
        (miso_cpp.cec2022, 1, 30, "one of 2, 10, 20, got 30"),
        (miso_cpp.cec2022, 1.5, 10, "func must be an integer"),
    ],
)
def test_bad_func_or_dim(factory, func, dim, text):
    with pytest.raises(ValueError, match=text.replace(".", r"\.")):
        factory(func, dim)


def test_bad_x_and_nan():
    p = miso_cpp.cec2022(4, 10)
    with pytest.raises(ValueError, match="x has 9 entries, expected 10"):
        p(np.zeros(9))
    with pytest.raises(ValueError, match="points have 11 coordinates, expected 10"):
        p(np.zeros((4, 11)))
    with pytest.raises(ValueError, match="3 dimensions"):
        p(np.zeros((2, 2, 10)))
    x = np.zeros(10)
    x[2] = np.nan
    assert np.isnan(p(x))
    X = np.zeros((3, 10))
    X[1, 0] = np.nan
    f = p(X)
    assert np.isnan(f[1]) and np.isfinite(f[[0, 2]]).all()
    assert p(np.zeros((0, 10))).shape == (0,)


def test_shipped_data_checksums_and_overrides(tmp_path, monkeypatch):
    sums = (DATA / "cec" / "SHA256SUMS").read_text().split("\n")
    entries = [line.split() for line in sums if line.strip()]
    assert {e[1] for e in entries} == {"cec2017.bin", "cec2022.bin"}
    for sha, name, *_ in entries:
        assert hashlib.sha256((DATA / "cec" / name).read_bytes()).hexdigest() == sha
    # A damaged copy is refused with the file named; MISO_CEC_DATA is honoured.
    raw = bytearray((DATA / "cec" / "cec2022.bin").read_bytes())
    raw[len(raw) // 2] ^= 0xFF
    (tmp_path / "cec").mkdir()
    (tmp_path / "cec" / "cec2022.bin").write_bytes(bytes(raw))
    with pytest.raises(RuntimeError, match="cec2022.bin' is damaged"):
        miso_cpp.cec2022(1, 10, data_dir=tmp_path)
    monkeypatch.setenv("MISO_CEC_DATA", str(tmp_path))
    with pytest.raises(ValueError, match="cec2017.bin"):
        miso_cpp.cec2017(1, 10)
    monkeypatch.delenv("MISO_CEC_DATA")
    assert miso_cpp.cec2017(1, 10).dim == 10


def _count_python_calls(fn):
    calls = 0

    def prof(frame, event, arg):
        nonlocal calls
        if event == "call":
            calls += 1

    sys.setprofile(prof)
    try:
        out = fn()
    finally:
        sys.setprofile(None)
    return out, calls


def test_batch_evaluation_makes_no_python_calls():
    p = miso_cpp.cec2017(10, 30)
    X = np.random.default_rng(1).uniform(-100, 100, (5000, 30))
    f, calls = _count_python_calls(lambda: p(X))
    assert f.shape == (5000,) and calls == 1  # the lambda itself, nothing per point


def test_minimize_runs_without_python_calls_per_evaluation():
    p = miso_cpp.cec2017(5, 10)
    kwargs = {"max_evals": 5000, "seed": 1}
    result, calls = _count_python_calls(lambda: miso_cpp.minimize(p, **kwargs))
    nfev = result.nfev
    assert 1000 <= nfev <= 5000
    # A Python objective costs at least one Python call per evaluation; a C++ problem only the
    # fixed overhead of the minimize() wrapper.
    assert calls < nfev / 10, (calls, nfev)
    # The same count with the problem wrapped in a Python function: one call per evaluation at
    # least, which shows the count would catch a per-evaluation round trip.
    bounds = list(zip(p.lower, p.upper))
    wrapped, wcalls = _count_python_calls(lambda: miso_cpp.minimize(lambda x: p(x), bounds, **kwargs))
    assert wcalls >= wrapped.nfev >= 1000
    np.testing.assert_allclose(wrapped.fun, result.fun, rtol=1e-12)  # same seed, same run


KERNEL_PROBE = """
import sys
import numpy as np
import miso_cpp
p = miso_cpp.cec2017(int(sys.argv[1]), int(sys.argv[2]))
X = np.asarray([float(v) for v in sys.argv[3].split(",")]).reshape(-1, int(sys.argv[2]))
print(",".join(repr(float(v)) for v in p(X)))
"""


def _probe(kernel, func, dim, X):
    import os
    import subprocess

    env = dict(os.environ, MISO_CEC_KERNEL=kernel)
    return subprocess.run([sys.executable, "-c", KERNEL_PROBE, str(func), str(dim), ",".join(repr(float(v)) for v in X.ravel())],
                          capture_output=True, text=True, env=env)


def _cpu_flags() -> set[str]:
    """The CPU's flags as Linux reports them (empty elsewhere)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return set()


X86 = platform.machine().lower() in ("x86_64", "amd64")
CPU_FLAGS = _cpu_flags()
# What each kernel needs from the CPU; plain and generic run everywhere.
KERNEL_NEEDS = {"plain": set(), "generic": set(), "avx2": {"avx2", "fma"}, "avx512": {"avx2", "fma", "avx512f"}}


def _cpu_has(kernel: str) -> bool:
    if kernel in ("avx2", "avx512") and not X86:
        return False
    return KERNEL_NEEDS[kernel] <= CPU_FLAGS


# Test ids say whether this CPU runs the kernel, so the output shows which ones were exercised.
KERNEL_CASES = [pytest.param(k, id=f"{k}-{'run' if _cpu_has(k) else 'cpu-lacks-it'}") for k in KERNEL_NEEDS]


@pytest.mark.skipif(not CPU_FLAGS, reason="needs /proc/cpuinfo to know the CPU's flags")
def test_the_available_kernels_are_the_ones_the_cpu_flags_allow():
    assert _core.cec_kernels_available() == [k for k in KERNEL_NEEDS if _cpu_has(k)]


@pytest.mark.parametrize("kernel", KERNEL_CASES)
def test_every_kernel_reproduces_every_reference_value(reference, kernel):
    """Each kernel the CPU has, chosen in the process, against all 1 140 official values; a kernel
    the CPU lacks is refused with a ValueError naming it."""
    values, points = reference
    saved = _core.cec_kernel()
    if not _cpu_has(kernel):
        with pytest.raises(ValueError, match=f"CEC kernel {kernel} is not supported by this CPU"):
            _core.set_cec_kernel(kernel)
        assert _core.cec_kernel() == saved
        return
    try:
        _core.set_cec_kernel(kernel)
        assert _core.cec_kernel() == kernel
        n = 0
        for (suite, func, dim), by_id in values.items():
            p = make(suite, func, dim)
            X = points[f"{suite}_f{func}_d{dim}"]
            want = np.array([by_id[i] for i in range(len(X))])
            got = p(X)
            assert_close(got, want)
            if kernel == "plain":
                np.testing.assert_array_equal(got, want)  # the organisers' loop, bit for bit
            n += len(X)
        assert n == 1140
    finally:
        _core.set_cec_kernel(saved)


def test_avx2_and_avx512_give_the_same_bits():
    """They compile the same operations in the same order; only the vector width differs."""
    kernels = _core.cec_kernels_available()
    if "avx512" not in kernels:
        assert not _cpu_has("avx512")
        return
    rng = np.random.default_rng(3)
    saved = _core.cec_kernel()
    try:
        for suite, cases in (("cec2017", _core.cec2017_available()), ("cec2022", _core.cec2022_available())):
            for func, dim in cases:
                p = make(suite, func, dim)
                X = np.vstack([rng.uniform(-100, 100, (40, dim)), p.shift + rng.uniform(-1e-3, 1e-3, (9, dim))])
                _core.set_cec_kernel("avx2")
                a = p(X)
                _core.set_cec_kernel("avx512")
                b = p(X)
                np.testing.assert_array_equal(a, b, err_msg=p.name)
    finally:
        _core.set_cec_kernel(saved)


@pytest.mark.skipif(not X86, reason="the AVX2 and AVX-512 kernels are compiled on x86-64 only")
def test_the_module_kernels_are_compiled_apart_for_their_isa():
    """What the module was built with, whatever CPU runs this: each vectorised kernel is the code
    of the module's own kernel source, compiled for its instruction set."""
    assert _core.cec_kernel_builds() == {
        "generic": {"isa": "baseline", "unit": "cec_kernels.cpp"},
        "avx2": {"isa": "avx2 fma", "unit": "cec_kernels.cpp"},
        "avx512": {"isa": "avx512f avx2 fma", "unit": "cec_kernels.cpp"},
    }


@pytest.mark.parametrize("kernel", KERNEL_CASES)
def test_every_kernel_through_the_environment(reference, kernel):
    """MISO_CEC_KERNEL forces a kernel; each one the CPU has reproduces the official values, one
    the CPU lacks is refused with a ValueError naming it."""
    values, points = reference
    for func, dim in [(5, 10), (10, 30), (17, 50), (20, 30), (26, 100), (27, 10)]:
        X = points[f"cec2017_f{func}_d{dim}"]
        want = np.array([values[("cec2017", func, dim)][i] for i in range(len(X))])
        run = _probe(kernel, func, dim, X)
        if not _cpu_has(kernel):
            assert run.returncode != 0
            assert f"ValueError: MISO_CEC_KERNEL={kernel}: this CPU has no {kernel} support" in run.stderr
            return
        assert run.returncode == 0, run.stderr
        got = np.array([float(v) for v in run.stdout.strip().split(",")])
        assert_close(got, want)
        if kernel == "plain":
            np.testing.assert_array_equal(got, want)  # the organisers' loop, bit for bit


def test_bad_kernel_name_is_a_value_error():
    run = _probe("sse9", 1, 10, np.zeros((1, 10)))
    assert run.returncode != 0
    assert "ValueError" in run.stderr and "got 'sse9'" in run.stderr


def test_bad_kernel_name_in_process_is_a_value_error():
    with pytest.raises(ValueError, match="kernel must be one of plain, generic, avx2, avx512, got 'sse9'"):
        _core.set_cec_kernel("sse9")
