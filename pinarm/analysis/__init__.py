"""Analysis of a robot's dynamics: equilibria, linearization, stability, Lyapunov functions,
controllability and linear designs, regions of attraction, dynamic regressors.

One concept per module:

- :mod:`~pinarm.analysis.equilibria`: forced and unforced equilibria, underactuated families.
- :mod:`~pinarm.analysis.linearize`: ``linearize(robot, q, v, tau) -> Linearization(A, B, ...)``.
- :mod:`~pinarm.analysis.stability`: eigenvalues, hyperbolicity, the indirect method.
- :mod:`~pinarm.analysis.lyapunov`: energy functions, V̇ along trajectories, MLS Example 4.5's
  skewed Lyapunov function, a numerical LaSalle check.
- :mod:`~pinarm.analysis.design`: controllability, LQR, pole placement, state feedback.
- :mod:`~pinarm.analysis.region_of_attraction`: simulation-based estimates on any executor.
- :mod:`~pinarm.analysis.monte_carlo`: robustness of a controller to drawn plant perturbations.
- :mod:`~pinarm.analysis.sweep`: how both split their simulations into tasks for an executor
  (serial, ``concurrent.futures``, Dask).
- :mod:`~pinarm.analysis.regressor`: Y(q, v, a) π = tau and base parameters.
- :mod:`~pinarm.analysis.variants`: copies of a robot with other force elements.
The errors and warnings they raise live in :mod:`pinarm.errors` (``NotAnEquilibriumError``,
``NotAnEquilibriumWarning``, ``UncontrollableError``), re-exported here.
"""

from pinarm.analysis.design import (
    LQR,
    Controllability,
    StateFeedback,
    controllability,
    lqr,
    place,
)
from pinarm.analysis.equilibria import (
    Equilibria,
    forced_equilibria,
    forced_equilibrium,
    is_equilibrium,
    static_force,
    unactuated_residual,
    unforced_equilibria,
)
from pinarm.analysis.linearize import (
    Linearization,
    finite_difference_linearization,
    linearize,
    state_derivative,
)
from pinarm.analysis.lyapunov import (
    EnergyFunction,
    LaSalleResult,
    LyapunovTrace,
    SkewedLyapunov,
    energy_function,
    lasalle_check,
    lyapunov_trace,
    power,
    skewed_lyapunov,
)
from pinarm.analysis.monte_carlo import (
    MonteCarlo,
    Perturbations,
    PlantParameters,
    monte_carlo,
    perturbed_plant,
)
from pinarm.analysis.region_of_attraction import (
    RegionOfAttraction,
    grid_samples,
    random_samples,
    region_of_attraction,
)
from pinarm.analysis.regressor import (
    PARAMETER_NAMES,
    Assumptions,
    BaseParameters,
    base_parameters,
    base_regressor,
    body_names,
    from_barycentric,
    parameter_names,
    regressor,
    stacked_regressor,
    standard_parameters,
    to_barycentric,
)
from pinarm.analysis.stability import Stability, classify
from pinarm.analysis.variants import viscous_damping, with_force_elements
from pinarm.errors import (
    NotAnEquilibriumError,
    NotAnEquilibriumWarning,
    UncontrollableError,
)

__all__ = [
    "LQR",
    "PARAMETER_NAMES",
    "Assumptions",
    "BaseParameters",
    "Controllability",
    "EnergyFunction",
    "Equilibria",
    "LaSalleResult",
    "Linearization",
    "LyapunovTrace",
    "MonteCarlo",
    "NotAnEquilibriumError",
    "NotAnEquilibriumWarning",
    "Perturbations",
    "PlantParameters",
    "RegionOfAttraction",
    "SkewedLyapunov",
    "Stability",
    "StateFeedback",
    "UncontrollableError",
    "base_parameters",
    "base_regressor",
    "body_names",
    "classify",
    "controllability",
    "energy_function",
    "finite_difference_linearization",
    "forced_equilibria",
    "forced_equilibrium",
    "from_barycentric",
    "grid_samples",
    "is_equilibrium",
    "lasalle_check",
    "linearize",
    "lqr",
    "lyapunov_trace",
    "monte_carlo",
    "parameter_names",
    "perturbed_plant",
    "place",
    "power",
    "random_samples",
    "region_of_attraction",
    "regressor",
    "skewed_lyapunov",
    "stacked_regressor",
    "standard_parameters",
    "state_derivative",
    "static_force",
    "to_barycentric",
    "unactuated_residual",
    "unforced_equilibria",
    "viscous_damping",
    "with_force_elements",
]
