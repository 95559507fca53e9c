"""Sphinx: prrr_pin's API reference, from its docstrings (built by tests/test_docs.py with
warnings as errors: sphinx-build -W -b html docs/api DIR)."""

from importlib import metadata

project = "prrr_pin"
author = "the prrr_pin developers"
copyright = "2026, the prrr_pin developers"
release = metadata.version("prrr_pin")
extensions = ["sphinx.ext.autodoc", "sphinx.ext.viewcode"]
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": True}
html_theme = "alabaster"
# a parameter typed ``type`` would otherwise also match every option class's ``type`` key
suppress_warnings = ["ref.python"]
exclude_patterns = ["_build"]
