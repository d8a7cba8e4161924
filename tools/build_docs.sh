#!/usr/bin/env bash
# Builds the reference site (Sphinx: the docs/ pages, the API from the installed package's
# docstrings, the CLI from its parsers, the gallery from examples/gallery) into build-docs/html,
# every warning an error. Uses the project environment tools/setup.sh made (MISO_VENV as there)
# and installs the package's [docs] extra into it when a docs tool is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${MISO_VENV:-.venv}
case "$VENV" in /*) ;; *) VENV="$PWD/$VENV" ;; esac
PY="$VENV/bin/python"
OUT=${DOCS_OUT:-build-docs}

if ! "$PY" -c "import sphinx, numpydoc, sphinx_gallery, myst_parser, sphinxarg, pydata_sphinx_theme" 2>/dev/null; then
  # The extra's requirements alone (the package itself is installed already, from its wheel).
  reqs=$("$PY" - <<'PYEOF'
try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib
with open("pyproject.toml", "rb") as f:
    print("\n".join(tomllib.load(f)["project"]["optional-dependencies"]["docs"]))
PYEOF
)
  mapfile -t reqs <<<"$reqs"
  "$PY" -m pip install --quiet "${reqs[@]}"
fi

# Figures are drawn off-screen; the gallery's runs are serial and short.
export MPLBACKEND=Agg
start=$(date +%s)
"$PY" -m sphinx -b html -W --keep-going -q -d "$OUT/doctrees" docs "$OUT/html"
# Text that extensions parse with docutils themselves (the CLI's help) reports its markup errors past
# Sphinx's -W; docutils leaves a "problematic" node in the page for each.
if bad=$(grep -rl --include='*.html' 'class="problematic"' "$OUT/html"); then
  echo "error: markup that could not be rendered, in: $bad" >&2
  exit 1
fi
echo "documentation built in $(( $(date +%s) - start )) s: $OUT/html/index.html"
