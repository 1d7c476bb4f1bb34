"""The worked examples of the sources, one module each; :mod:`pinarm.examples.tour` runs them.

Each example module defines ``KEY`` (its tour key), ``run() -> Report`` and nothing the tour
needs to know more; the tour discovers the modules and orders them as DESIGN.md lists them.
"""
