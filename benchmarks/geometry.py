"""Collision checks and distances: ``pinarm.geometry`` against coal on the URDF's own meshes.

Robot: ``panda_arm`` (the Panda with its fingers locked), its 44 checked geometry pairs (the
SRDF's disabled pairs and the bodies joined by a joint left out). Configurations: random within
the joint limits (seeded), about 4 % of them in self-contact. Every timed call takes the next
configuration of the list, cycling (one configuration timed over and over would let coal's
cached GJK guesses flatter every variant). Variants, interleaved in shuffled rounds, same run:

* ``in_collision``: coal's ``computeCollisions`` (through Pinocchio, stop at the first contact)
  on the raw meshes (the reference) and on their convex hulls, and ``robot.in_collision`` (a
  dynamic AABB tree broad phase and the hulls, the pairs within 5 mm decided on the meshes, the
  input check of q);
* ``min_distance``: coal's ``computeDistances`` on the hulls (the smallest of the pairs) against
  ``robot.min_distance``; the raw meshes' ``computeDistances`` timed beside them (its distances
  are not the hulls': larger or equal, and 0 in contact where hulls give the penetration);
* ``distance_constraints``: the velocity-damper rows with a box obstacle by the arm
  (influence 5 cm), for the record.

Verification, outside the timing, on every configuration: ``robot.in_collision`` never misses a
contact of the raw meshes (VerificationError otherwise) and its false alarms are counted (also on
configurations within 1 cm of the contact boundary, where they happen), ``robot.min_distance``
equals coal's on the hulls to 1e-5 m (coal's default GJK tolerance, 1e-6 relative, against
pinarm's 1e-9).

Targets (issue 21): ``in_collision`` ≤ 30 µs and ``min_distance`` ≤ 200 µs median on panda_arm.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import coal
import numpy as np
import pinocchio as pin

import pinarm
from benchmarks import harness
from benchmarks.harness import Benchmark, Variant
from pinarm.geometry import Box, distance_constraints

NAME = "geometry"
ROBOT = "panda_arm"
TARGET_COLLISION_NS = 30e3
TARGET_DISTANCE_NS = 200e3
BOX = np.array([[1.0, 0, 0, 0.5], [0, 1, 0, 0.0], [0, 0, 1, 0.35], [0, 0, 0, 1]])


def raw_coal(
    robot: pinarm.Robot, obstacles: Sequence[tuple[str, Any, pin.SE3]] = ()
) -> dict[str, Any]:
    """Coal on the URDF's meshes as they are and on their convex hulls, built here from the URDF
    without pinarm.geometry, the fingers locked as in panda_arm, the robot's geometry pairs;
    ``obstacles`` (name, coal shape, placement) are added first, for robots that carry them."""
    info = robot.info
    full = pin.buildModelFromUrdf(str(info.urdf))
    meshes = pin.buildGeomFromUrdf(
        full,
        str(info.urdf),
        pin.GeometryType.COLLISION,
        package_dirs=[str(p) for p in info.package_dirs],
    )
    q_ref = pin.neutral(full)
    ids = []
    for name, values in info.locked_joints:
        jid = full.getJointId(name)
        q_ref[full.idx_qs[jid] : full.idx_qs[jid] + full.nqs[jid]] = values
        ids.append(jid)
    model, (meshes,) = pin.buildReducedModel(full, [meshes], ids, q_ref)
    for name, shape, placement in obstacles:
        meshes.addGeometryObject(pin.GeometryObject(name, 0, 0, placement, shape))
    ours = robot.collision_model.geometry
    names = [g.name for g in ours.geometryObjects]
    for pair in ours.collisionPairs:
        a, b = names[pair.first], names[pair.second]
        meshes.addCollisionPair(pin.CollisionPair(meshes.getGeometryId(a), meshes.getGeometryId(b)))
    hulls = meshes.copy()
    for g in hulls.geometryObjects:
        if isinstance(g.geometry, coal.BVHModelBase):
            g.geometry.buildConvexRepresentation(False)
            g.geometry = g.geometry.convex
    return {
        "model": model,
        "data": model.createData(),
        "meshes": (meshes, pin.GeometryData(meshes)),
        "hulls": (hulls, pin.GeometryData(hulls)),
    }


def cycling(fn: Callable[[np.ndarray], Any], items: Sequence[np.ndarray]) -> Callable[[], Any]:
    """A no-argument function whose k-th call returns fn(items[k mod len(items)])."""
    n = len(items)
    cursor = [0]

    def call() -> Any:
        i = cursor[0]
        cursor[0] = i + 1 if i + 1 < n else 0
        return fn(items[i])

    return call


def ticking(name: str, fn: Callable[[np.ndarray], Any], items: Sequence[np.ndarray], note: str):
    return Variant(name, cycling(fn, items), lambda _: (), note=note)


def near_boundary(
    robot: pinarm.Robot, contact: Callable[[np.ndarray], bool], free: list, hit: list
) -> list[np.ndarray]:
    """Configurations within 1 cm (in q, rad) of the meshes' contact boundary: bisection between
    a free and a colliding configuration, then 11 points across it."""
    out = []
    for lo, hi in zip(free, hit, strict=False):
        for _ in range(30):
            mid = (lo + hi) / 2
            lo, hi = (lo, mid) if contact(mid) else (mid, hi)
        direction = (hi - lo) / np.linalg.norm(hi - lo)
        out += [lo + s * direction for s in np.linspace(-1e-2, 1e-2, 11)]
    return out


@harness.runner(NAME)
def run(bench: Benchmark) -> None:
    n = 50 if bench.tiny else 1000 if bench.quick else 4000
    robot = pinarm.load(ROBOT)
    coal_models = raw_coal(robot)
    model, data = coal_models["model"], coal_models["data"]
    meshes, mesh_data = coal_models["meshes"]
    hulls, hull_data = coal_models["hulls"]

    def mesh_collision(q: np.ndarray) -> bool:
        return pin.computeCollisions(model, data, meshes, mesh_data, q, True)

    def hull_collision(q: np.ndarray) -> bool:
        return pin.computeCollisions(model, data, hulls, hull_data, q, True)

    def hull_distance(q: np.ndarray) -> float:
        k = pin.computeDistances(model, data, hulls, hull_data, q)
        return hull_data.distanceResults[k].min_distance

    def mesh_distance(q: np.ndarray) -> float:
        k = pin.computeDistances(model, data, meshes, mesh_data, q)
        return mesh_data.distanceResults[k].min_distance

    rng = np.random.default_rng(2026)
    configurations = [robot.random_configuration(rng) for _ in range(n)]
    # --- verification over every configuration
    truth = [mesh_collision(q) for q in configurations]
    ours = [robot.in_collision(q) for q in configurations]
    free = [q for q, t in zip(configurations, truth, strict=True) if not t]
    hit = [q for q, t in zip(configurations, truth, strict=True) if t]
    near = near_boundary(robot, mesh_collision, free, hit[: max(10, n // 20)])
    near_truth = [mesh_collision(q) for q in near]
    near_ours = [robot.in_collision(q) for q in near]
    missed = sum(t and not o for t, o in zip(truth + near_truth, ours + near_ours, strict=True))
    if missed:
        raise harness.VerificationError(f"robot.in_collision missed {missed} mesh contacts")
    gap = max(abs(robot.min_distance(q) - hull_distance(q)) for q in configurations)
    if gap > 1e-5:  # coal's default GJK tolerance (1e-6, relative) against pinarm's 1e-9
        raise harness.VerificationError(f"robot.min_distance differs from coal's by {gap:.3g} m")
    false_random = sum(o and not t for t, o in zip(truth, ours, strict=True))
    false_near = sum(o and not t for t, o in zip(near_truth, near_ours, strict=True))
    bench.extra[ROBOT] = {
        "configurations": n,
        "in contact (meshes)": sum(truth),
        "false alarms": false_random,
        "near-boundary configurations": len(near),
        "near-boundary in contact (meshes)": sum(near_truth),
        "near-boundary false alarms": false_near,
        "missed contacts": missed,
        "geometry pairs": len(robot.collision_model.geometry.collisionPairs),
        "max |min_distance − coal on hulls| [m]": gap,
    }

    # --- timing; the first configuration (timed first, verified below) is one all agree on
    start = next(i for i, q in enumerate(configurations) if not truth[i] and not ours[i])
    order = configurations[start:] + configurations[:start]
    bench.case(
        "in_collision",
        ROBOT,
        [
            ticking("coal, meshes", mesh_collision, order, "computeCollisions on the raw meshes"),
            ticking("coal, hulls", hull_collision, order, "computeCollisions on convex hulls"),
            ticking(
                "robot.in_collision",
                robot.in_collision,
                order,
                "hulls, broad phase (dynamic AABB tree), input check",
            ),
        ],
        [()],
    )
    bench.case(
        "min_distance",
        ROBOT,
        [
            ticking("coal, hulls", hull_distance, order, "computeDistances on convex hulls"),
            ticking("robot.min_distance", robot.min_distance, order, "hulls, input check"),
        ],
        [()],
    )
    slow = harness.Settings(repeats=5 if not bench.tiny else 2, batch_ns=20_000_000, warmup_ns=0)
    bench.measure(
        "min_distance, meshes",
        ROBOT,
        [ticking("coal, meshes", mesh_distance, order, "computeDistances on the raw meshes")],
        settings=slow,
    )
    boxed = pinarm.load(ROBOT)
    boxed.add_obstacle("box", Box(0.2, 0.2, 0.2), BOX)
    bench.measure(
        "distance_constraints",
        ROBOT,
        [
            ticking(
                "distance_constraints",
                lambda q: distance_constraints(boxed, q, influence=0.05),
                order,
                "velocity-damper rows, a box by the arm, influence 5 cm",
            )
        ],
    )
    bench.target(
        f"robot.in_collision, {ROBOT}",
        bench.median("in_collision", ROBOT, "robot.in_collision"),
        "<=",
        TARGET_COLLISION_NS,
        note="median over interleaved rounds, cycling through random configurations",
        family=f"in_collision ≤ {harness.fmt_ns(TARGET_COLLISION_NS)}",
        unit="ns",
    )
    bench.target(
        f"robot.min_distance, {ROBOT}",
        bench.median("min_distance", ROBOT, "robot.min_distance"),
        "<=",
        TARGET_DISTANCE_NS,
        note="median over interleaved rounds, cycling through random configurations",
        family=f"min_distance ≤ {harness.fmt_ns(TARGET_DISTANCE_NS)}",
        unit="ns",
    )
    bench.notes.append(
        "Every timed call takes the next configuration of the list (the per-call time includes "
        "the closure that picks it, about 0.1 µs)."
    )


def report(data: dict[str, Any]) -> str:
    """The RESULTS.md section of this benchmark."""
    fmt = harness.fmt_ns
    out = ["## Collision checks and distances (`benchmarks/geometry.py`)\n"]
    out.append(
        "`panda_arm`'s self-collision pairs; each call takes the next of a list of random "
        "configurations. `coal, meshes` is coal (through Pinocchio) on the URDF's collision "
        "meshes as they are; `coal, hulls` on their convex hulls, which pinarm uses.\n"
    )
    rows = []
    for group in ("in_collision", "min_distance", "min_distance, meshes", "distance_constraints"):
        case = harness.find_case(data, group, ROBOT)
        for v in case["variants"]:
            rows.append([group, v["name"], fmt(v["median_ns"]), fmt(v["p95_ns"]), v["note"]])
    out.append(
        harness.markdown_table(["quantity", "variant", "median", "p95", "what"], rows, "llrrl")
    )
    extra = data["extra"].get(ROBOT, {})
    out.append(
        f"Verified on {extra.get('configurations')} random configurations "
        f"({extra.get('in contact (meshes)')} in contact) and "
        f"{extra.get('near-boundary configurations')} within 1 cm of the contact boundary "
        f"({extra.get('near-boundary in contact (meshes)')} in contact): "
        f"{extra.get('missed contacts')} contacts missed; false alarms: "
        f"{extra.get('false alarms')} random, "
        f"{extra.get('near-boundary false alarms')} near the boundary (the pairs the hulls "
        "find within 5 mm are decided on the meshes).\n"
    )
    for note in data.get("notes", []):
        out.append(f"> {note}\n")
    out.append(harness.targets_section(data, _statements(data)))
    return "\n".join(out)


def _statements(data: dict[str, Any]) -> list[str]:
    fmt = harness.fmt_ns
    median = harness.median_of
    meshes = median(data, "in_collision", ROBOT, "coal, meshes")
    ours = median(data, "in_collision", ROBOT, "robot.in_collision")
    distance = median(data, "min_distance", ROBOT, "robot.min_distance")
    mesh_distance = median(data, "min_distance, meshes", ROBOT, "coal, meshes")
    return [
        f"- `robot.in_collision` takes {fmt(ours)} against {fmt(meshes)} for coal on the raw "
        f"meshes ({meshes / ours:.1f}× faster).",
        f"- `robot.min_distance` takes {fmt(distance)} against {fmt(mesh_distance)} for coal's "
        "distances on the raw meshes.",
    ]


main = harness.entry(run, __doc__)


if __name__ == "__main__":
    raise SystemExit(main())
