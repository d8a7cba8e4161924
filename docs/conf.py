"""Sphinx configuration of the miso_cpp reference site (built by tools/build_docs.sh).

The Markdown pages of docs/ are read as they are (myst-parser); the API reference is generated from
the installed package's ``__all__`` lists (docs/api/_generate.py), the CLI reference from its argparse
parsers (sphinx-argparse), and the gallery from examples/gallery/ (sphinx-gallery).
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

import miso_cpp
from sphinx import addnodes
from sphinx.transforms.post_transforms import SphinxPostTransform
from sphinx.util.nodes import make_refnode

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "api"))

import _generate  # noqa: E402

project = "miso_cpp"
author = "miso_cpp contributors"
copyright = "miso_cpp contributors"
release = miso_cpp.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinxarg.ext",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
# The generated pages (docs/api/generated, docs/_generated, the gallery's docs/auto_examples) live
# beside the sources and are git-ignored.

# -- Markdown pages -------------------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 4
# A link resolves in the standard, Python and C++ domains only (sphinx-argparse's domain cannot
# resolve a general cross-reference).
myst_ref_domains = ["std", "py", "cpp"]

# -- Folders the pages link to --------------------------------------------------------------------
# The pages link to folders of tables (read as folders on a code host); the site gives each such
# folder a page listing its documents, and a link to the folder leads there.
LINK = re.compile(r"\]\(([^)#\s]+/)\)")


def write_folder_pages(src: Path, out_dir: Path) -> dict[Path, str]:
    """For every folder a Markdown page links to (``[text](some/folder/)``): a page in ``out_dir``
    listing the folder's documents. Returns folder -> the page's docname."""
    if out_dir.exists():
        shutil.rmtree(out_dir)
    out_dir.mkdir(parents=True)
    pages: dict[Path, str] = {}
    for md in sorted(src.rglob("*.md")):
        for target in LINK.findall(md.read_text(encoding="utf-8")):
            folder = (md.parent / target).resolve()
            if "://" in target or not folder.is_dir() or folder in pages:
                continue
            rel = folder.relative_to(src).as_posix()
            name = rel.replace("/", "--")
            docs = sorted(p.relative_to(src).with_suffix("").as_posix() for p in folder.rglob("*.md"))
            entries = "".join(f"/{d}\n" for d in docs)
            (out_dir / f"{name}.md").write_text(
                f"# {rel}/\n\n```{{toctree}}\n:maxdepth: 1\n\n{entries}```\n", encoding="utf-8")
            pages[folder] = f"{out_dir.relative_to(src).as_posix()}/{name}"
    return pages


FOLDER_PAGES = write_folder_pages(HERE, HERE / "_generated")


class FolderLinks(SphinxPostTransform):
    """A Markdown link to a folder of FOLDER_PAGES leads to that folder's page (before myst-parser's
    own resolution, which knows documents only)."""

    default_priority = 8

    def run(self, **kwargs):
        for node in list(self.document.findall(addnodes.pending_xref)):
            if node.get("reftype") != "myst":
                continue
            refdoc = node.get("refdoc", self.env.docname)
            folder = (Path(self.env.doc2path(refdoc)).parent / node["reftarget"]).resolve()
            docname = FOLDER_PAGES.get(folder)
            if docname is not None:
                node.replace_self(make_refnode(self.app.builder, refdoc, docname, None, node[0].deepcopy()))


def _title_tables(app, docname, source):
    """A table page (a folder page's document) starts with its bold caption: that is its title."""
    if not any(docname.startswith(Path(p).relative_to(HERE).as_posix() + "/") for p in FOLDER_PAGES):
        return
    text = source[0]
    if text.lstrip().startswith("#"):
        return
    first, _, rest = text.lstrip().partition("\n")
    caption = re.fullmatch(r"\*\*(.+)\*\*", first.strip())
    source[0] = f"# {caption.group(1)}\n{rest}" if caption else f"# {Path(docname).name}\n\n{text}"


def setup(app):
    app.add_post_transform(FolderLinks)
    app.connect("source-read", _title_tables)


# -- API reference --------------------------------------------------------------------------------
_generate.write_api_pages(HERE / "api" / "generated")
autosummary_generate = False
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "none"  # numpydoc's Parameters section carries the types
autodoc_inherit_docstrings = False
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = False

# -- Gallery --------------------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples" / "gallery"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "abort_on_example_error": True,
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    "plot_gallery": "True",
}

# -- HTML -----------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"miso_cpp {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": [],
}
html_show_sourcelink = False
html_static_path: list[str] = []
