"""Text and LaTeX renderings of a :class:`~pinarm.symbolic.derive.Derivation`.

Indices are printed 1-based as in the sources (M_11, Γ_112); in LaTeX the symbols read
q_1, \\dot q_1, m_1, c_{1x}, I_{1,xx}, d_{2x}, g_0.
"""

from __future__ import annotations

import re

import sympy as sp

from pinarm.symbolic.derivation import Derivation, nonzero_christoffel

__all__ = ["latex", "text"]

_PATTERNS = (
    (re.compile(r"^qdd(\d+)$"), r"\\ddot{q}_{\1}"),
    (re.compile(r"^qd(\d+)$"), r"\\dot{q}_{\1}"),
    (re.compile(r"^q(\d+)$"), r"q_{\1}"),
    (re.compile(r"^tau(\d+)$"), r"\\tau_{\1}"),
    (re.compile(r"^m(\d+)$"), r"m_{\1}"),
    (re.compile(r"^c(\d+)([xyz])$"), r"c_{\1\2}"),
    (re.compile(r"^d(\d+)([xyz])$"), r"d_{\1\2}"),
    (re.compile(r"^I(\d+)([xyz]{2})$"), r"I_{\1,\2}"),
    (re.compile(r"^g0$"), r"g_{0}"),
)


def _latex_name(name: str) -> str:
    for pattern, replacement in _PATTERNS:
        if pattern.match(name):
            return pattern.sub(replacement, name)
    return name


def _names(derivation: Derivation) -> dict[sp.Symbol, str]:
    symbols = (*derivation.q, *derivation.qd, *derivation.qdd, *derivation.tau)
    return {s: _latex_name(s.name) for s in (*symbols, *derivation.parameters)}


def _tex(expr: sp.Basic, names: dict[sp.Symbol, str]) -> str:
    return sp.latex(expr, symbol_names=names)


def _header(derivation: Derivation) -> list[str]:
    kind = "the robot's numbers" if derivation.numeric else "symbolic link parameters"
    coordinates = ", ".join(
        f"q{i + 1} = {name} ({kind_})"
        for i, (name, kind_) in enumerate(zip(derivation.joints, derivation.kinds, strict=True))
    )
    return [
        f"{derivation.robot}: M(q) q'' + C(q, q') q' + g(q) = tau ({kind}; "
        f"derived in {derivation.seconds:.2f} s)",
        f"coordinates: {coordinates}",
        f"gravity: {list(derivation.gravity)} m/s^2",
    ]


def _parameter_lines(derivation: Derivation) -> list[str]:
    if not derivation.parameters:
        return []
    pairs = ", ".join(f"{s.name} = {v:g}" for s, v in derivation.parameters.items())
    lines = [f"parameters [SI]: {pairs}"]
    unused = derivation.unused_parameters
    if unused:
        lines.append("not in the dynamics: " + ", ".join(s.name for s in unused))
    return lines


def text(derivation: Derivation) -> str:
    """A plain-text listing: M (upper triangle), C, the nonzero Γ_ijk, g, V, the equations."""
    d = derivation
    n = d.n
    lines = _header(d) + _parameter_lines(d) + ["", "M(q) (symmetric):"]
    lines += [f"  M{i + 1}{j + 1} = {sp.sstr(d.M[i, j])}" for i in range(n) for j in range(i, n)]
    lines += ["", "C(q, q') (MLS eq. 4.23, Christoffel symbols):"]
    lines += [f"  C{i + 1}{j + 1} = {sp.sstr(d.C[i, j])}" for i in range(n) for j in range(n)]
    gamma = nonzero_christoffel(d)
    lines += ["", f"nonzero Christoffel symbols ({len(gamma)} of {n**3}):"]
    lines += [f"  Gamma{i}{j}{k} = {sp.sstr(v)}" for (i, j, k), v in gamma.items()]
    lines += ["", "g(q) = dV/dq:"]
    lines += [f"  g{i + 1} = {sp.sstr(d.g[i])}" for i in range(n)]
    lines += ["", f"V = {sp.sstr(d.V)}", f"T = {sp.sstr(d.T)}", "", "Euler-Lagrange equations:"]
    lines += [f"  {sp.sstr(eq.lhs)} = {eq.rhs}" for eq in d.equations]
    return "\n".join(lines) + "\n"


def latex(derivation: Derivation) -> str:
    """A LaTeX fragment (``align*`` environments): M, C, the nonzero Γ_ijk, g and the equations."""
    d = derivation
    names = _names(d)
    q = sp.Matrix(d.q)
    lines = [f"% {line}" for line in _header(d) + _parameter_lines(d)]
    lines += [
        r"\begin{align*}",
        rf"M({_tex(q.T, names)}) &= {_tex(d.M, names)} \\",
        rf"C(q, \dot{{q}}) &= {_tex(d.C, names)} \\",
        rf"g(q) &= {_tex(d.g, names)} \\",
        rf"V(q) &= {_tex(d.V, names)}",
        r"\end{align*}",
    ]
    gamma = nonzero_christoffel(d)
    if gamma:
        lines.append(r"\begin{align*}")
        rows = [rf"\Gamma_{{{i}{j}{k}}} &= {_tex(v, names)}" for (i, j, k), v in gamma.items()]
        lines.append(" \\\\\n".join(rows))
        lines.append(r"\end{align*}")
    lines.append(r"\begin{align*}")
    rows = [rf"{_tex(eq.lhs, names)} &= {_tex(eq.rhs, names)}" for eq in d.equations]
    lines.append(" \\\\\n".join(rows))
    lines.append(r"\end{align*}")
    return "\n".join(lines) + "\n"
