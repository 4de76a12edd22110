"""The baselines' candidate actions: every frontier plus every closed openable object or door.

Read from the SceneGraph only (its ``map_state`` is the robot's own map), never from ground
truth. Candidates that already failed, and frontiers the robot already drove to, are left
out, so a baseline does not repeat an action forever.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from momallm_pipeline.data import Action, SceneGraph, StepRecord

from . import navigation as nav


@dataclass(frozen=True)
class Candidate:
    """One action a baseline may take, with what is needed to cost it."""

    action: Action
    xy: tuple[float, float]
    is_frontier: bool


@dataclass(frozen=True)
class RegionParams:
    """Where the skills stand for each candidate kind (mirror the skill radii; metres)."""

    frontier_radius: float = 0.4
    interact_radius: float = 1.4
    interact_min_distance: float = 0.8
    revisit_radius: float = 0.75  # a frontier this close to an earlier explore target is skipped


def room_label(sg: SceneGraph, room_id: int | None) -> str:
    room = sg.rooms.get(room_id) if room_id is not None else None
    return room.label if room is not None else "unassigned"


def candidates(sg: SceneGraph, history: Sequence[StepRecord], params: RegionParams) -> list[Candidate]:
    # Tried before: a failure is not repeated, and an opened object stays opened (a map that
    # still shows it closed is only stale).
    tried_objects = {r.action.target_id for r in history if r.action.name in ("go_to_and_open", "close")}
    visited = [r.action.point for r in history if r.action.name == "explore" and r.action.point is not None]
    out: list[Candidate] = []
    for f in sg.frontiers:
        if any(math.dist(f.point, p) < params.revisit_radius for p in visited):
            continue
        act = Action(name="explore", room=room_label(sg, f.room_id), target_id=f.frontier_id,
                     point=(float(f.point[0]), float(f.point[1])))
        out.append(Candidate(act, act.point, True))  # type: ignore[arg-type]
    for o in sorted(sg.objects.values(), key=lambda o: o.instance_id):
        if not (o.openable and o.state == "closed") or o.instance_id in tried_objects:
            continue
        xy = (float(o.position[0]), float(o.position[1]))
        act = Action(name="go_to_and_open", room=room_label(sg, o.room_id), object=o.category,
                     target_id=o.instance_id, point=xy)
        out.append(Candidate(act, xy, False))
    for d in sorted(sg.doors.values(), key=lambda d: d.instance_id):
        if d.instance_id in sg.objects or d.state != "closed" or d.instance_id in tried_objects:
            continue
        xy = (float(d.position[0]), float(d.position[1]))
        room = d.rooms[0] if d.rooms else None
        act = Action(name="go_to_and_open", room=room_label(sg, room), object="door",
                     target_id=d.instance_id, point=xy)
        out.append(Candidate(act, xy, False))
    return out


def candidate_costs(sg: SceneGraph, cands: Sequence[Candidate], params: RegionParams,
                    cost_params: nav.CostParams) -> np.ndarray:
    """Path cost from the robot into each candidate's standing region (``inf`` if
    unreachable): one Dijkstra over the cost map, then the minimum over each region."""
    state = sg.map_state
    if state is None:
        raise ValueError("the scene graph carries no map_state; the greedy planner needs the BEV map")
    cost = nav.cost_map_of(state, cost_params)
    start = tuple(state.frame.to_cell(sg.robot.pose.xy))
    if not state.frame.contains(np.array(start)):
        return np.full(len(cands), np.inf)
    field, _ = nav.cost_field(cost, start)
    out = np.full(len(cands), np.inf)
    for k, c in enumerate(cands):
        if c.is_frontier:
            region = nav.point_region(cost, c.xy, params.frontier_radius)
        else:
            seen = state.objects.get(int(c.action.target_id))  # type: ignore[arg-type]
            fp = seen.footprint if seen is not None else None
            region = nav.object_region(cost, state.occupancy, c.xy, params.interact_radius, fp,
                                       params.interact_min_distance)
        if region.any():
            out[k] = float(field[region].min())
    return out
