"""Identification: pinarm's ``identify`` against FIGAROH's estimation step on one Panda log.

The log: the "true" Panda of the ``panda_identification`` tour entry (inertias ±15 %, centres
of mass ±1 cm, 1 kg at the flange, viscous 0.05–0.6 N m s/rad and Coulomb 0.2–1.2 N m friction)
following an excitation of ``panda_arm`` (:func:`pinarm.identification.excitation`, 5 harmonics,
10 s period) sampled at 1 kHz (quick runs: fewer samples over one period): its exact q, v, a
and its inverse dynamics plus torque noise σ = 0.05 N m (20 000 samples in a full run). Held
out: another excitation (random, seed 5), 5 000 samples with the same noise. Both tools get the
same arrays (no filtering: the estimation step alone; pinarm's ``Measurements(...,
cutoff=None)``).

* ``pinarm``: ``identify(panda_arm, log, method=...)`` for ``ols``, ``wls`` and ``consistent``
  (viscous, Coulomb and offset columns per joint), timed whole (stacking, base parameters,
  solve, %σ).
* ``FIGAROH`` (``figaroh`` 1.x, its Python functions driven with a plain configuration dict
  instead of its YAML files and robot class): ``tools.regressor.build_regressor_basic``
  (friction and offset columns: the same 91 columns, joint-major rows),
  ``get_index_eliminate`` + ``build_regressor_reduced`` (zero columns out),
  ``tools.qrdecomposition.QRDecomposer().double_decomposition`` (base parameters by pivoted QR,
  then the least-squares estimate) and ``identification_tools.relative_stdev`` (%σ): its
  ordinary least-squares estimation step. FIGAROH's consistent estimation needs picos and its
  robot and YAML machinery, so ``consistent`` is pinarm's alone.

Checked before anything is reported: both tools find the same rank, and pinarm's ``ols``
prediction on the held-out log equals FIGAROH's to 1e-8 relative (VerificationError otherwise).
Stacking speed: the regressor with friction columns on the log's states, rows (samples × 7)
per second, each tool's own builder. Times are wall times (``time.perf_counter``), medians over
the repeats, the variants interleaved per repeat. The excitation's optimization (default
settings, ``panda_arm``) is timed in a full run: its condition number against Gaz et al.'s
121.88 and the issue's 3-minute budget.

Targets: ``identify`` on the 20 000-sample log ≤ 10 s (``consistent``), ``ols`` ≤ 2 s; the
excitation better conditioned than 121.88 within 180 s.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import numpy as np

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark
from pinarm.examples.panda_identification import true_arm
from pinarm.identification import (
    Measurements,
    excitation,
    identification_regressor,
    identify,
)

NAME = "identification"
ROBOT = "panda_arm"
RATE = 1e3  # [Hz]
NOISE = 0.05  # [N m]
SAMPLES = {"full": 20_000, "quick": 2_000, "tiny": 300}
HELD_OUT = {"full": 5_000, "quick": 1_000, "tiny": 200}
PERIOD = 10.0  # [s]
METHODS = ("ols", "wls", "consistent")
TARGET_IDENTIFY_S, TARGET_OLS_S = 10.0, 2.0
GAZ_CONDITION, TARGET_EXCITATION_S = 121.88, 180.0
AGREEMENT = 1e-8


def _log(
    nominal: pinarm.Robot, plant: pinarm.Robot, reference: Any, n: int, seed: int, t0: float
) -> tuple[np.ndarray, ...]:
    t = t0 + np.arange(n) * max(1.0 / RATE, PERIOD / n)  # at least one period
    Q, V, A = reference(t)
    tau = plant.rnea(Q, V, A) + np.random.default_rng(seed).normal(0.0, NOISE, (n, nominal.nv))
    return t, Q, V, A, tau


class Figaroh:
    """FIGAROH's estimation step on pinarm's arrays (module docstring)."""

    def __init__(self, robot: pinarm.Robot, modules: dict[str, Any]) -> None:
        self.m = modules
        self.robot = SimpleNamespace(model=robot.model, data=robot.model.createData())
        self.config = {
            "has_friction": True,
            "has_joint_offset": True,
            "act_idxv": list(range(robot.nv)),
            "is_joint_torques": True,
        }
        params = modules["parameter"].get_standard_parameters(robot.model, self.config)
        joints = list(robot.model.names[1:])
        params.update({f"{k}_{j}": 0.0 for k in ("fv", "fs", "off") for j in joints})
        self.params = params
        self.nv = robot.nv

    def regressor(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        return self.m["regressor"].build_regressor_basic(self.robot, Q, V, A, self.config)

    def estimate(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray, tau: np.ndarray) -> Any:
        reg = self.m["regressor"]
        W = self.regressor(Q, V, A)
        y = tau.T.ravel()  # FIGAROH's rows are joint-major
        eliminated, kept = reg.get_index_eliminate(W, self.params, 1e-6)
        W_e = reg.build_regressor_reduced(W, eliminated)
        decomposer = self.m["qr"].QRDecomposer()
        W_b, _, _, phi_b = decomposer.double_decomposition(y, W_e, kept)[:4]
        std = self.m["tools"].relative_stdev(W_b, phi_b, y)
        return SimpleNamespace(
            eliminated=eliminated, base=list(decomposer.base_indices), phi=phi_b, std=std
        )

    def predict(self, fit: Any, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        W_e = self.m["regressor"].build_regressor_reduced(self.regressor(Q, V, A), fit.eliminated)
        return (W_e[:, fit.base] @ fit.phi).reshape(self.nv, -1).T


def _figaroh() -> tuple[dict[str, Any] | None, str | None]:
    package, missing = harness.optional("figaroh")
    if package is None:
        return None, missing
    names = {
        "regressor": "figaroh.tools.regressor",
        "qr": "figaroh.tools.qrdecomposition",
        "tools": "figaroh.identification.identification_tools",
        "parameter": "figaroh.identification.parameter",
    }
    return {key: importlib.import_module(name) for key, name in names.items()}, None


def _timed(function: Callable[[], Any]) -> tuple[float, Any]:
    start = time.perf_counter()
    out = function()
    return time.perf_counter() - start, out


def _median(x: np.ndarray) -> float:
    """Median of the finite entries (FIGAROH's %σ is NaN where its covariance is negative)."""
    x = np.asarray(x, dtype=float)
    return float(np.median(x[np.isfinite(x)]))


def _rms(x: np.ndarray) -> list[float]:
    return np.sqrt(np.mean(x**2, axis=0)).tolist()


@harness.runner(NAME)
def run(bench: Benchmark) -> None:
    size = "tiny" if bench.tiny else "quick" if bench.quick else "full"
    repeats = 1 if bench.quick else 3
    nominal = pinarm.load(ROBOT)
    plant = true_arm(nominal)
    reference = excitation(nominal, period=PERIOD, iterations=0 if bench.quick else 25)
    held = excitation(nominal, period=PERIOD, iterations=0, rng=5)
    t, Q, V, A, tau = _log(nominal, plant, reference, SAMPLES[size], seed=1, t0=0.0)
    th, Qh, Vh, Ah, tauh = _log(nominal, plant, held, HELD_OUT[size], seed=2, t0=0.37)
    data = Measurements(t, Q, tau, V, A, cutoff=None)
    held_out = Measurements(th, Qh, tauh, Vh, Ah, cutoff=None)

    modules, missing = _figaroh()
    figaroh = Figaroh(nominal, modules) if modules is not None else None
    if figaroh is None:
        bench.notes.append(f"FIGAROH not measured ({missing}): install the bench extra")

    times: dict[str, list[float]] = {m: [] for m in METHODS}
    times.update({"FIGAROH ols": [], "stack pinarm": [], "stack FIGAROH": []})
    fits: dict[str, Any] = {}
    tasks: dict[str, Callable[[], Any]] = {
        m: (lambda m=m: identify(nominal, data, method=m)) for m in METHODS
    }
    tasks["stack pinarm"] = lambda: identification_regressor(nominal, Q, V, A)
    if figaroh is not None:
        tasks["FIGAROH ols"] = lambda: figaroh.estimate(Q, V, A, tau)
        tasks["stack FIGAROH"] = lambda: figaroh.regressor(Q, V, A)
    rng = np.random.default_rng(3)
    for _ in range(repeats):
        order = list(tasks)
        rng.shuffle(order)
        for name in order:
            seconds, out = _timed(tasks[name])
            times[name].append(seconds)
            if not name.startswith("stack"):
                fits[name] = out
    median = {k: float(np.median(v)) for k, v in times.items() if v}

    rows = SAMPLES[size] * nominal.nv
    results: dict[str, Any] = {"samples": SAMPLES[size], "held_out_samples": HELD_OUT[size]}
    results["excitation_condition"] = reference.condition_number
    for m in METHODS:
        fit = fits[m]
        results[m] = {
            "rank": len(fit.base_names),
            "seconds": median[m],
            "held_out_rms": fit.rms(held_out).tolist(),
            "residual_rms": fit.residual_rms.tolist(),
            "median_std_percent": _median(fit.std_percent),
        }
    results["stacking_rows_per_s"] = {"pinarm": rows / median["stack pinarm"]}
    if figaroh is not None:
        fit = fits["FIGAROH ols"]
        predicted = figaroh.predict(fit, Qh, Vh, Ah)
        ours = fits["ols"].predict(Qh, Vh, Ah)
        error = float(np.abs(predicted - ours).max() / max(1.0, float(np.abs(ours).max())))
        if len(fit.phi) != results["ols"]["rank"] or error > AGREEMENT:
            raise harness.VerificationError(
                f"FIGAROH rank {len(fit.phi)} vs pinarm {results['ols']['rank']}; "
                f"held-out predictions differ by {error:.3g} (relative)"
            )
        results["FIGAROH ols"] = {
            "rank": len(fit.phi),
            "seconds": median["FIGAROH ols"],
            "held_out_rms": _rms(tauh - predicted),
            "median_std_percent": _median(fit.std),
            "max_relative_difference_to_pinarm_ols": error,
        }
        results["stacking_rows_per_s"]["FIGAROH"] = rows / median["stack FIGAROH"]
        results["FIGAROH ols ÷ pinarm ols (time)"] = median["FIGAROH ols"] / median["ols"]
    results["times_s"] = times

    if not bench.quick:
        ex = excitation(nominal)
        results["default_excitation"] = {
            "condition_number": ex.condition_number,
            "initial_condition_number": ex.initial_condition_number,
            "seconds": ex.seconds,
            "iterations": ex.iterations,
        }
        bench.target(
            "excitation: condition number (panda_arm, default settings)",
            ex.condition_number,
            "<=",
            GAZ_CONDITION,
            note=f"column-scaled base regressor with friction; Gaz et al. {GAZ_CONDITION}",
            unit="",
        )
        bench.target(
            "excitation: optimization time",
            ex.seconds,
            "<=",
            TARGET_EXCITATION_S,
            note=f"{ex.iterations} SLSQP iterations, analytic gradient",
            unit="s",
        )
    bench.extra.update(results)
    scale = f"{SAMPLES[size]}-sample log"
    bench.target(
        f"identify consistent, {scale}",
        median["consistent"],
        "<=",
        TARGET_IDENTIFY_S,
        note="the slowest method; the target is for 20 000 samples",
        unit="s",
    )
    bench.target(f"identify ols, {scale}", median["ols"], "<=", TARGET_OLS_S, note="", unit="s")
    bench.notes.append(
        f"{repeats} repeat(s), variants shuffled per repeat; {SAMPLES[size]} identification "
        f"samples, {HELD_OUT[size]} held-out samples, torque noise σ = {NOISE} N m."
    )


def report(data: dict[str, Any]) -> str:
    """The RESULTS.md section of this benchmark."""
    extra = data["extra"]
    out = ["## Identification (`benchmarks/identification.py`)\n"]
    out.append(
        "One simulated Panda log (the tour's true arm on an excitation, exact q, v, a, torque "
        "noise 0.05 N m), identified by pinarm's `identify` and by FIGAROH's estimation step "
        "(regressor, zero columns out, double QR and least squares, %σ) on the same arrays; "
        "held-out RMS on another trajectory. The median %σ are not comparable one to one: "
        "each tool picks its own base parameters (other pivot columns, so other "
        "combinations of the standard ones).\n"
    )
    rows = []
    for name in (*METHODS, "FIGAROH ols"):
        entry = extra.get(name)
        if entry is None:
            continue
        rms = ", ".join(f"{x:.3g}" for x in entry["held_out_rms"])
        label = name if name.startswith("FIGAROH") else f"pinarm {name}"
        rows.append(
            [
                label,
                str(entry["rank"]),
                f"{entry['seconds']:.3g} s",
                rms,
                f"{entry['median_std_percent']:.3g}",
            ]
        )
    out.append(
        f"{extra.get('samples')} samples ({extra.get('held_out_samples')} held out).\n\n"
        + harness.markdown_table(
            ["estimate", "rank", "time (median)", "held-out RMS per joint [N m]", "median %σ"],
            rows,
            "lrrll",
        )
    )
    speed = extra.get("stacking_rows_per_s", {})
    out.append(
        "Stacking (regressor with friction columns): "
        + ", ".join(f"{k} {v:,.0f} rows/s" for k, v in speed.items())
        + ".\n"
    )
    default = extra.get("default_excitation")
    if default:
        out.append(
            f"Excitation (default settings, `panda_arm`): condition number "
            f"{default['condition_number']:.3g} "
            f"(random start {default['initial_condition_number']:.3g}; "
            f"Gaz et al. {GAZ_CONDITION}) in {default['seconds']:.1f} s, "
            f"{default['iterations']} iterations.\n"
        )
    for note in data.get("notes", []):
        out.append(f"> {note}\n")
    out.append(harness.targets_section(data, []))
    return "\n".join(out)


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
