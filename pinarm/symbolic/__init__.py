"""Symbolic dynamics: closed forms derived from a URDF, generated code, and the PoE route.

Three routes to the same dynamics, independent of one another:

* :func:`derive` (:mod:`.derive`; its result, a :class:`Derivation`, is in :mod:`.derivation`):
  the Lagrangian with sympy, from the Pinocchio model's kinematic tree and inertias: M(q), the
  Christoffel symbols, C(q, q̇), g(q), T, V and the Euler–Lagrange equations, exact (rational
  numbers or symbols ``m1, c1x, I1xx, d2x, g0``);
* :func:`compile_dynamics` (:mod:`.codegen`): the derived M, C, g and τ as generated Python
  functions (scalar ``math`` and numpy over batches), cached on disk;
* :func:`poe_model` (:mod:`.poe`): M(q) and C(q, q̇) by the product-of-exponentials formulas of
  MLS Proposition 4.3 with numpy, a check of Pinocchio's ``crba`` that does not call it.

Example::

    import pinarm
    from pinarm import symbolic

    robot = pinarm.load("planar_2r_point_mass")
    d = symbolic.derive(robot, numeric=False)     # m1, c1x, m2, c2x, d2x, g0 as symbols
    d.M, d.C, d.g, d.christoffel, d.equations
    print(symbolic.latex(d))
    dyn = symbolic.compile_dynamics(robot)        # generated closed form, cached
    dyn.tau([0.5, 0.2], [0.8, -0.3], [25.7, 8.3])
    symbolic.poe_model(robot).M([0.5, 0.2])       # MLS eq. (4.29)

``pinarm derive NAME [--latex]`` prints :func:`derive_command`'s text.
"""

from __future__ import annotations

from pinarm.symbolic.codegen import (
    GeneratedDynamics,
    cache_directory,
    compile_dynamics,
    generate,
    generate_source,
)
from pinarm.symbolic.derivation import Derivation, nonzero_christoffel
from pinarm.symbolic.derive import DEFAULT_MAX_JOINTS, derive, is_zero, links, trig_polynomial
from pinarm.symbolic.poe import PoEModel, poe_mass_matrix, poe_model
from pinarm.symbolic.printing import latex, text

__all__ = [
    "DEFAULT_MAX_JOINTS",
    "Derivation",
    "GeneratedDynamics",
    "PoEModel",
    "cache_directory",
    "compile_dynamics",
    "derive",
    "derive_command",
    "generate",
    "generate_source",
    "is_zero",
    "latex",
    "links",
    "nonzero_christoffel",
    "poe_mass_matrix",
    "poe_model",
    "text",
    "trig_polynomial",
]


def derive_command(name: str, latex: bool = False) -> str:
    """What ``pinarm derive NAME [--latex]`` prints: the symbolic dynamics of a robot.

    The link parameters are symbols (``numeric=False``; their values are listed in the
    header), so that the output reads like the sources' formulas.

    Args:
        name: a robot name or URDF path, as :func:`pinarm.load` accepts.
        latex: LaTeX (``align*`` environments) instead of plain text.

    Raises:
        UnknownNameError: an unknown robot.
        InputError: a robot with unsupported joints or more than
            :data:`DEFAULT_MAX_JOINTS` joints.
    """
    from pinarm.robot import load
    from pinarm.symbolic import printing

    derivation = derive(load(name), numeric=False)
    return printing.latex(derivation) if latex else printing.text(derivation)
