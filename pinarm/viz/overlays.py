"""What is drawn over a robot's motion to explain it: :class:`Overlays`.

All positions are in the robot's base frame [m] (the frame of :meth:`pinarm.Robot.tip_position`);
the viewer applies the same view transform to them as to the robot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinarm.errors import InputError
from pinarm.validation import describe, scalar

__all__ = ["Overlays", "points"]


def points(x: ArrayLike, name: str, rows: int | None = None) -> NDArray[np.float64]:
    """``x`` as a finite float64 array of shape (rows, 3) (any number of rows when None)."""
    try:
        arr = np.array(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(name, "an array of 3-D points, shape (M, 3)", describe(x)) from None
    if arr.ndim != 2 or arr.shape[1] != 3 or (rows is not None and arr.shape[0] != rows):
        expected = "shape (M, 3)" if rows is None else f"shape ({rows}, 3)"
        raise InputError(name, f"an array of 3-D points, {expected}", describe(x))
    if not np.isfinite(arr).all():
        raise InputError(name, "finite values", "an array with NaN or inf")
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class Overlays:
    """Geometry drawn with a playback; every field is optional.

    Attributes:
        desired_tip: the desired tip path [m], shape (M, 3), drawn as a green line (any M >= 2;
            it need not be sampled at the trajectory's times).
        slot: the two end points of a slot or any straight guide [m], shape (2, 3), drawn as a
            dark bar.
        force: a force acting at the tip [N], shape (N, 3), one row per trajectory sample,
            drawn as an arrow from the tip (red) whose length is ``force_scale`` × ‖f‖.
        force_scale: arrow length per newton [m/N]; default: the largest force is drawn a
            quarter of the scene's size long.
        trace: draw the tip's path as it is travelled (orange), and a marker on the tip.
        collisions: draw the robot's obstacles and a red marker at each link pair's first
            contact during the motion (:mod:`pinarm.viz.collision`; robots with obstacles only).
        collision_geometry: draw the robot's own collision shapes moving with it (a robot
            with collision geometry only).
    """

    desired_tip: np.ndarray | None = None
    slot: np.ndarray | None = None
    force: np.ndarray | None = None
    force_scale: float | None = None
    trace: bool = True
    collisions: bool = True
    collision_geometry: bool = False

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if self.desired_tip is not None:
            desired = points(self.desired_tip, "overlays.desired_tip")
            if desired.shape[0] < 2:
                raise InputError(
                    "overlays.desired_tip", "at least 2 points", describe(self.desired_tip)
                )
            set_(self, "desired_tip", desired)
        if self.slot is not None:
            slot = points(self.slot, "overlays.slot", rows=2)
            if np.linalg.norm(slot[1] - slot[0]) == 0:
                raise InputError("overlays.slot", "two distinct end points", slot.tolist())
            set_(self, "slot", slot)
        if self.force is not None:
            set_(self, "force", points(self.force, "overlays.force"))
        if self.force_scale is not None:
            set_(self, "force_scale", scalar(self.force_scale, "force_scale", positive=True))
        if not isinstance(self.trace, bool):
            raise InputError("overlays.trace", "True or False", describe(self.trace))
        for name in ("collisions", "collision_geometry"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"overlays.{name}", "True or False", describe(getattr(self, name)))

    def check(self, samples: int) -> None:
        """Raise InputError if ``force`` does not have one row per trajectory sample."""
        if self.force is not None and self.force.shape[0] != samples:
            raise InputError(
                "overlays.force",
                f"one force per trajectory sample, shape ({samples}, 3)",
                describe(self.force),
            )

    @property
    def empty(self) -> bool:
        """True when nothing is drawn over the motion."""
        return (
            self.desired_tip is None and self.slot is None and self.force is None and not self.trace
        )
