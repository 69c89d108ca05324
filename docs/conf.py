"""Sphinx configuration for the riverice documentation.

Build with ``python -m sphinx -W -b html docs docs/_build/html`` (a warning is an
error; ``tests/test_docs.py`` does the same into a temporary directory).

Environment switches (all optional):

``RIVERICE_DOCS_EXECUTE``
    How myst-nb executes the tutorial notebooks: ``cache`` (default: execute once,
    reuse until the notebook changes), ``force`` or ``off`` (render without outputs;
    the test suite uses this because ``tests/test_notebooks.py`` already executes
    every notebook).
``RIVERICE_DOCS_VERIFY``
    ``committed`` (default) includes the verification report committed in
    ``docs/verification_report/``; ``run`` runs ``riverice verify --quick`` at build
    time and includes its fresh report; ``off`` includes none.
``RIVERICE_DOCS_GALLERY``
    ``run`` (default) runs each method-comparison script in quick mode and
    includes its figures; ``off`` includes the scripts without running them.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(DOCS / "_ext"))

import riverice  # noqa: E402

# notebook kernels and comparison scripts run in subprocesses: let them import this
# checkout of riverice even when it is not installed
os.environ["PYTHONPATH"] = os.pathsep.join(
    p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p
)

project = "riverice"
author = "riverice developers"
copyright = "2026, riverice developers"
version = release = riverice.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_nb",
    "riverice_docs",
]

exclude_patterns = [
    "_build",
    "generated/gallery/*/*",
    "generated/*_toc.rst",
    "generated/invariants.rst",
    "generated/scenario_keys.rst",
    "generated/fig4_study_*.rst",
    "generated/verification/**",
    "verification_report",
    "measured/**.md",
    "gallery_results",
    "snippets",
    "**.ipynb_checkpoints",
    "jupyter_execute",
]
templates_path: list[str] = []
html_static_path: list[str] = []
html_theme = "alabaster"
html_theme_options = {
    "description": "SPH simulation of river ice dynamics",
    "fixed_sidebar": True,
}
nitpicky = False
suppress_warnings = ["mystnb.unknown_mime_type"]

# --- autodoc + numpydoc -----------------------------------------------------
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # numpydoc sections carry the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# --- myst / myst-nb ---------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath"]
nb_execution_mode = os.environ.get("RIVERICE_DOCS_EXECUTE", "cache")
nb_execution_timeout = 120
nb_execution_raise_on_error = True
nb_execution_cache_path = str(DOCS / "_build" / ".jupyter_cache")  # gitignored
# The notebook kernels inherit this environment: a non-interactive MPLBACKEND
# (e.g. Agg, common on headless machines and CI) would stop their inline backend
# from drawing, and the rendered tutorials would have no figures.
os.environ.pop("MPLBACKEND", None)

# --- riverice_docs extension (docs/_ext/riverice_docs.py) -------------------
riverice_root = str(ROOT)
riverice_gallery_mode = os.environ.get("RIVERICE_DOCS_GALLERY", "run")
#: Method-comparison scripts shown in the gallery, in order. A plain name is run as
#: ``python verification/<script> --quick --output <dir>``; a ``(name, [args])`` entry
#: gives its own arguments, with ``{out}`` standing for the output folder. Each run must
#: write PNGs into the folder (and may write ``summary.md`` there) within
#: ``riverice_gallery_timeout`` seconds. A ``{"script": ..., "args": [...]}`` entry is too
#: slow for a docs build: its outputs are committed (in ``"results"``, a folder of the
#: repository, else ``docs/gallery_results/<name>/`` written by ``docs/update_gallery.py``)
#: and only copied at build time.
riverice_gallery = [
    "compare_kernels.py",
    ("compare_neighbour_searches.py", ["--max-n", "10000", "--repeats", "1", "--out", "{out}"]),
    # slow (jam simulations, minutes): show the committed run of
    # `compare_boundaries.py --medium` (the fig4 case's quick geometry, current methods:
    # stick-slip bank friction, Pariset-Hausser rest state). The paper-size run in
    # verification/results/boundaries/compare_boundaries/ predates those methods.
    {
        "script": "compare_boundaries.py",
        "args": ["--medium"],
        "results": "verification/results/boundaries/compare_boundaries_medium",
    },
    "compare_laws.py",
]
riverice_gallery_timeout = 180
riverice_verify_mode = os.environ.get("RIVERICE_DOCS_VERIFY", "committed")
riverice_verify_timeout = 300
