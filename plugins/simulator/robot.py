"""The kinematic mobile base: a vertical cylinder that is teleported, never simulated.

Collision is checked exactly against the world's solid boxes (circle vs rotated
rectangle in the floor plane, for boxes whose height range meets the base's), which is
vectorised and independent of pybullet's broadphase caching. The base also exists as a
collision-only pybullet body (no visual, so the head camera never sees it), so that door
swings can be tested against it with ``getClosestPoints``.
"""

from __future__ import annotations

import math

import numpy as np

from momallm_pipeline.data import Pose2D


def circle_box_distance(x: float, y: float, boxes: dict[str, np.ndarray]) -> np.ndarray:
    """Floor-plane distance from (x, y) to each box's footprint (0 inside)."""
    c, s = np.cos(boxes["yaw"]), np.sin(boxes["yaw"])
    dx, dy = x - boxes["centre"][:, 0], y - boxes["centre"][:, 1]
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    qx = np.maximum(np.abs(lx) - boxes["half"][:, 0], 0.0)
    qy = np.maximum(np.abs(ly) - boxes["half"][:, 1], 0.0)
    return np.hypot(qx, qy)


class KinematicBase:
    """Pose and footprint of the robot; ``radius`` and ``height`` in metres."""

    def __init__(self, client: int, radius: float = 0.25, height: float = 1.3, clearance: float = 0.02) -> None:
        import pybullet as pb

        self.pb, self.client = pb, client
        self.radius, self.height, self.clearance = float(radius), float(height), float(clearance)
        shape = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=self.radius, height=self.height - self.clearance,
                                        physicsClientId=client)
        self.uid = pb.createMultiBody(0, shape, -1, basePosition=[0.0, 0.0, -10.0], physicsClientId=client)
        self.pose = Pose2D(0.0, 0.0, 0.0)

    def colliding(self, pose: Pose2D, boxes: dict[str, np.ndarray], ignore: set[int]) -> list[int]:
        """Body uids the base would penetrate at ``pose`` (ignoring ``ignore``)."""
        centre, half = boxes["centre"], boxes["half"]
        zlo, zhi = centre[:, 2] - half[:, 2], centre[:, 2] + half[:, 2]
        band = (zhi > self.clearance) & (zlo < self.height)
        if ignore:
            band &= ~np.isin(boxes["uid"], list(ignore))
        dist = circle_box_distance(pose.x, pose.y, boxes)
        hit = band & (dist < self.radius - 1e-4)
        return sorted(set(boxes["uid"][hit].tolist()))

    def place(self, pose: Pose2D) -> None:
        """Move the base (no checks)."""
        z = self.clearance + (self.height - self.clearance) / 2
        q = (0.0, 0.0, math.sin(pose.yaw / 2), math.cos(pose.yaw / 2))
        self.pb.resetBasePositionAndOrientation(self.uid, [pose.x, pose.y, z], q, physicsClientId=self.client)
        self.pose = Pose2D(float(pose.x), float(pose.y), float(math.remainder(pose.yaw, 2 * math.pi)))
