"""Opening and closing doors, cabinets and drawers: reach, facing and swing checks.

A part is opened by setting its joint to the open limit (doors 90 deg, drawers pulled out)
in three increments; at each increment the moving links are tested against the robot
and nearby bodies with ``getClosestPoints``. Anything in the way stops the motion, the
part returns to where it was, and the reason names the blocker. A room door swings
into its ``swing_into`` room when that side is clear, else the other way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from momallm_pipeline.data import Pose2D

from .bullet_world import BulletWorld, Instance
from .robot import KinematicBase, circle_box_distance

WALL_TOLERANCE = 0.035  # m of penetration into walls that is not a block: a leaf's edge turns into its jamb
                        # by up to half its thickness (2 cm); swinging into a wall goes far deeper
BODY_TOLERANCE = 0.002  # m of penetration into anything else that is not a block
SWING_STEPS = (1 / 3, 2 / 3, 1.0)


@dataclass(frozen=True)
class Reach:
    """How close and how square the robot must be to operate something."""

    distance: float = 1.8  # m from the base centre to the nearest point of the door leaf / front
    facing_deg: float = 60.0  # max angle between the heading and the direction to its centre


def front_of(world: BulletWorld, inst: Instance) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """(segment start, segment end, centre, outward normal or None) in world (x, y): the
    door leaf as it is now, or a container's front face."""
    if inst.kind == "door":
        boxes = world.boxes()
        sel = np.nonzero(boxes["uid"] == inst.uid)[0]
        k = int(sel[np.argmax(boxes["half"][sel, 0])])
        c, h, yaw = boxes["centre"][k, :2], boxes["half"][k, 0], boxes["yaw"][k]
        axis = np.array([math.cos(yaw), math.sin(yaw)])
        return c - axis * h, c + axis * h, np.asarray(inst.door.center, float), None
    item = inst.item
    w, d, _ = item.size
    a = np.asarray(item.to_world(-w / 2, -d / 2))
    b = np.asarray(item.to_world(w / 2, -d / 2))
    return a, b, np.asarray(item.front_point()), np.asarray(item.front_normal())


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = float(np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def access_problem(world: BulletWorld, pose: Pose2D, inst: Instance, reach: Reach) -> str | None:
    """Why the robot at ``pose`` cannot operate ``inst`` now, or None if it can."""
    a, b, centre, normal = front_of(world, inst)
    p = np.array([pose.x, pose.y])
    name = f"{inst.category} {inst.iid}"
    dist = _segment_distance(p, a, b)
    if dist > reach.distance:
        return f"too far: {name} is {dist:.2f} m away, reach is {reach.distance:.2f} m"
    if normal is not None and float(np.dot(p - centre, normal)) < 0.0:
        return f"not in front of {name}: its front faces the other way"
    to = centre - p
    if np.linalg.norm(to) > 1e-6:
        off = abs(math.degrees(math.remainder(math.atan2(to[1], to[0]) - pose.yaw, 2 * math.pi)))
        if off > reach.facing_deg:
            return f"not facing {name}: it is {off:.0f} deg off the heading (limit {reach.facing_deg:.0f} deg)"
    return None


def _candidates(world: BulletWorld, inst: Instance, robot: KinematicBase) -> list[int]:
    """Bodies that a moving part of ``inst`` could touch: those near its swing area."""
    boxes = world.boxes()
    if inst.kind == "door":
        centre, span = np.asarray(inst.door.hinge_point()), inst.door.width + 0.1
    else:
        w, d, _ = inst.item.size
        centre, span = np.asarray(inst.item.center), math.hypot(w, d) / 2 + max(w, d) + 0.1
    near = circle_box_distance(centre[0], centre[1], boxes) < span
    inside = {i.uid for i in world.instances.values() if i.container == inst.iid}
    uids = set(boxes["uid"][near].tolist()) - world.floor_uids - inside - {inst.uid}
    return sorted(uids | {robot.uid})


def _blocker(world: BulletWorld, inst: Instance, robot: KinematicBase, candidates: list[int]) -> int | None:
    pb, c = world.pb, world.client
    for part in inst.parts:
        for uid in candidates:
            tol = WALL_TOLERANCE if uid in world.wall_uids else BODY_TOLERANCE
            pts = pb.getClosestPoints(inst.uid, uid, 0.0, linkIndexA=part.link, physicsClientId=c)
            if any(pt[8] < -tol for pt in pts):
                return uid
    return None


def _name(world: BulletWorld, robot: KinematicBase, uid: int) -> str:
    if uid == robot.uid:
        return "the robot"
    if uid in world.wall_uids:
        return "a wall"
    for inst in world.instances.values():
        if inst.uid == uid:
            return f"{inst.category} {inst.iid}"
    return f"body {uid}"


def move_parts(world: BulletWorld, inst: Instance, robot: KinematicBase, target: list[float]) -> str | None:
    """Move every part of ``inst`` to ``target`` in increments; on a block, restore the
    previous state and return what blocked it."""
    start = world.joint_values(inst.iid)
    candidates = _candidates(world, inst, robot)
    was_open = inst.is_open
    for frac in SWING_STEPS:
        world.set_joint(inst.iid, [s + (t - s) * frac for s, t in zip(start, target)])
        uid = _blocker(world, inst, robot, candidates)
        if uid is not None:
            world.set_joint(inst.iid, start)
            inst.is_open = was_open
            return _name(world, robot, uid)
    return None


def open_targets(world: BulletWorld, inst: Instance, pose: Pose2D) -> list[list[float]]:
    """Joint targets to try, best first. A room door swings into the room the layout hangs
    it for (``DoorSlot.swing_into``: a room, not the corridor, so an open leaf never closes a
    passage); only when that side is blocked (the robot stands in the sweep) does it swing
    the other way. A door to the outside, or one whose swing room is unknown, swings away
    from the robot."""
    if inst.kind != "door":
        return [[p.open_values[0] for p in inst.parts]]
    d = inst.door
    sign = 1.0 if d.hinge == "min" else -1.0
    e = np.array([sign, 0.0]) if d.wall_axis == "x" else np.array([0.0, sign])
    into = next((r for r in world.layout.rooms if r.room_id == d.swing_into), None)
    if into is not None:
        side = np.asarray(d.center) - np.asarray(into.center)  # "away" from the swing room's side
    else:
        side = np.array([pose.x, pose.y]) - np.asarray(d.center)

    def towards_side(angle: float) -> float:
        c, s = math.cos(angle), math.sin(angle)
        return float(np.dot([c * e[0] - s * e[1], s * e[0] + c * e[1]], side))

    values = sorted(inst.parts[0].open_values, key=towards_side)
    return [[v] for v in values]
