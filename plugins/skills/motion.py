"""Low-level motion of the base with step accounting and perception on the way.

Accounting (METHOD.md "Episodes and metrics"): each forward increment of at most
``step_size`` metres is one low-level step; each turn increment of at most
``turn_step_deg`` degrees is one step; an open or close adds ``interaction_steps``.
Partial increments count as a whole step (0.25 m = 3 steps at 0.1 m).
The robot renders a frame and updates the map every ``observe_every`` motion steps and
whenever it stops, so the map grows while it drives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from momallm_pipeline.data import MapState, Pose2D, SkillResult

from momallm_pipeline_plugins.common.navigation import wrap_angle


@dataclass
class MotionLog:
    """What one skill's motion cost so far."""

    steps: int = 0
    distance: float = 0.0
    interactions: int = 0
    trajectory: list[tuple[float, float]] = field(default_factory=list)
    state_changed: bool = False

    def result(self, status: str, reason: str) -> SkillResult:
        return SkillResult(status=status, reason=reason, low_level_steps=self.steps,  # type: ignore[arg-type]
                           distance=round(self.distance, 6), interactions=self.interactions,
                           trajectory=list(self.trajectory), state_changed=self.state_changed)


class Motion:
    """Drives the simulator's base kinematically and keeps the map current."""

    def __init__(self, simulator, mapper, step_size: float, turn_step_deg: float, observe_every: int) -> None:
        self.sim = simulator
        self.mapper = mapper
        self.step_size = float(step_size)
        self.turn_step = math.radians(float(turn_step_deg))
        self.observe_every = max(1, int(observe_every))
        self.log = MotionLog()
        self._since_obs = 0

    def start(self) -> MotionLog:
        """Begin a new skill: a fresh log."""
        self.log = MotionLog()
        self._since_obs = 0
        return self.log

    @property
    def pose(self) -> Pose2D:
        return self.sim.robot_pose()

    def observe(self) -> MapState:
        self._since_obs = 0
        self.log.state_changed = True
        return self.mapper.update(self.sim.observe())

    def _stepped(self) -> bool:
        """Count one motion step; True if a frame was taken."""
        self.log.steps += 1
        self._since_obs += 1
        if self._since_obs >= self.observe_every:
            self.observe()
            return True
        return False

    def turn_to(self, yaw: float, on_frame=None) -> str:
        """Turn in place to ``yaw`` in increments: ``"arrived"``, ``"blocked"`` (a turn
        collided; it stops there) or ``"interrupted"`` (``on_frame()`` said so after a frame)."""
        pose = self.pose
        delta = wrap_angle(yaw - pose.yaw)
        n = int(math.ceil(abs(delta) / self.turn_step - 1e-9))
        for k in range(1, n + 1):
            new = Pose2D(pose.x, pose.y, wrap_angle(pose.yaw + delta * k / n))
            if not self.sim.set_robot_pose(new, check_collision=True):
                self.observe()
                return "blocked"
            if self._stepped() and on_frame is not None and on_frame():
                return "interrupted"
        return "arrived"

    def turn_full(self) -> None:
        """A full turn on the spot (the look-around), observing along the way."""
        pose = self.pose
        n = int(math.ceil(2 * math.pi / self.turn_step - 1e-9))
        for k in range(1, n + 1):
            new = Pose2D(pose.x, pose.y, wrap_angle(pose.yaw + 2 * math.pi * k / n))
            if not self.sim.set_robot_pose(new, check_collision=True):
                break
            self._stepped()
        self.observe()

    def drive_to(self, xy: np.ndarray, on_frame=None) -> str:
        """Face ``xy`` and drive straight to it in increments.

        Returns ``"arrived"``, ``"blocked"`` (a move collided; the robot stays at its last
        free pose) or ``"interrupted"`` (``on_frame()`` returned True after a new frame,
        e.g. because the rest of the path became blocked in the map)."""
        pose = self.pose
        d = np.asarray(xy, dtype=float) - np.array(pose.xy)
        dist = float(np.hypot(*d))
        if dist < 1e-6:
            return "arrived"
        yaw = math.atan2(d[1], d[0])
        if abs(wrap_angle(yaw - pose.yaw)) > 1e-6:
            turned = self.turn_to(yaw, on_frame)
            if turned != "arrived":
                return turned
        n = int(math.ceil(dist / self.step_size - 1e-9))
        x0, y0 = pose.x, pose.y
        for k in range(1, n + 1):
            frac = k / n
            new = Pose2D(x0 + d[0] * frac, y0 + d[1] * frac, yaw)
            if not self.sim.set_robot_pose(new, check_collision=True):
                self._mark_stop()
                self.observe()
                return "blocked"
            self.log.distance += dist / n
            if self._stepped() and on_frame is not None and on_frame():
                self._mark_stop()
                return "interrupted"
        self._mark_stop()
        return "arrived"

    def _mark_stop(self) -> None:
        p = self.pose
        if not self.log.trajectory or self.log.trajectory[-1] != (p.x, p.y):
            self.log.trajectory.append((float(p.x), float(p.y)))

    def interact(self, steps: int) -> None:
        self.log.steps += int(steps)
        self.log.interactions += 1
