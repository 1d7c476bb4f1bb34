"""The worked examples of the sources, one module each; :mod:`pinarm.examples.tour` runs them.

Each example module defines ``KEY`` (its tour key), ``run() -> Report`` and nothing the tour
needs to know more; the tour discovers the modules and orders them by source (the notes, the
exam, then MLS ch. 4: :data:`pinarm.examples.tour.ORDER`).
"""

__all__: list[str] = []  # the examples are modules of their own (pinarm.examples.tour runs them)
