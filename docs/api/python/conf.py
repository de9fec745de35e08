# Sphinx configuration of the Python API reference (Debian's python3-sphinx),
# built by scripts/test.d/docs.sh with -W (every warning fails):
#   PYTHONPATH=build/python sphinx-build -W -b html docs/api/python build/docs/api/python
# autodoc imports the module dcservo (the build tree's, with its compiled part).
import os

_root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
with open(os.path.join(_root, "VERSION")) as f:
    release = version = f.read().strip()

project = "dcservo"
author = "the dcservo developers"
copyright = "2026, the dcservo developers"
extensions = ["sphinx.ext.autodoc"]
master_doc = "index"
exclude_patterns = ["_build"]
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": True}
html_theme = "alabaster"
html_static_path = []
# The figures (dcservo.plot) import matplotlib with a non-interactive backend.
os.environ.setdefault("MPLBACKEND", "Agg")
