"""The C++ headers keep their layers: the core (miso/core) includes no header above it, so an
algorithm, the registry table or the NLopt-compatible interface can change without the core."""

from __future__ import annotations

import re
from pathlib import Path

INCLUDE = Path(__file__).resolve().parents[2] / "cpp" / "include" / "miso"


def _miso_includes(header: Path) -> list[str]:
    return re.findall(r'^\s*#\s*include\s*[<"](miso/[^>"]+)[>"]', header.read_text(encoding="utf-8"), re.M)


def test_the_core_includes_only_core_headers():
    headers = sorted((INCLUDE / "core").glob("*.hpp"))
    assert headers, INCLUDE
    above = {h.name: [i for i in _miso_includes(h) if not i.startswith("miso/core/")] for h in headers}
    assert {k: v for k, v in above.items() if v} == {}
