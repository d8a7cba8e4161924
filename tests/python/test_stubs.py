"""The committed type stubs match the compiled module."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import miso_cpp


def test_stub_file_is_current(tmp_path):
    import pybind11_stubgen  # noqa: F401
    committed = Path(miso_cpp.__file__).with_name("_core.pyi")
    assert committed.exists(), "the package must ship _core.pyi"
    assert committed.with_name("py.typed").exists(), "the package must ship py.typed"
    subprocess.run(
        [sys.executable, "-m", "pybind11_stubgen", "miso_cpp._core", "-o", str(tmp_path)],
        check=True,
        capture_output=True,
    )
    fresh = (tmp_path / "miso_cpp" / "_core.pyi").read_text()
    assert fresh == committed.read_text(), "regenerate with: pybind11-stubgen miso_cpp._core -o <dir>"
