"""``skills=default``: navigate, go_to_and_open, close, explore and done on the BEV map.

Every skill plans with A*/Dijkstra on the cost map of ``plugins/common/navigation.py``,
drives in low-level increments (see ``motion.py`` for the step accounting), perceives on
the way, and re-plans when the map shows the rest of its path blocked or a move collides.
A skill returns ``invalid_argument`` without moving when the action cannot apply (set
``invalid_reason``, an unknown target, opening something open), ``failure`` when it ran
and did not achieve its goal, ``success`` otherwise; the reason says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import OCCUPIED, UNEXPLORED, Action, EpisodeSpec, MapState, SceneGraph, SkillResult
from momallm_pipeline.hookspecs import StageImpl, hookimpl

from momallm_pipeline_plugins.common import navigation as nav

from .motion import Motion


@dataclass
class DefaultSkillsConfig(StageConfig):
    """Skill parameters. Distances in metres, angles in degrees, costs per cell (free = 1)."""

    impl: str = "default"
    step_size: float = 0.1  # forward distance of one low-level step
    turn_step_deg: float = 10.0  # rotation of one low-level step
    interaction_steps: int = 30  # low-level steps charged per open or close
    observe_every: int = 3  # render + map update every this many motion steps (and at stops)
    look_around: bool = True  # reset(): turn a full circle to perceive the start
    navigate_radius: float = 1.5  # navigate ends within this distance of the object ...
    navigate_min_distance: float = 0.4  # ... and not closer than this
    interact_radius: float = 1.4  # pre-grasp pose for open/close: within this distance ...
    interact_min_distance: float = 0.8  # ... and not closer, so a swinging front misses the base
    door_cone_deg: float = 50.0  # doors: stand within this angle of the door's normal
    front_cone_deg: float = 60.0  # containers: stand within this angle of the side it was seen from
    door_step_through: float = 1.0  # after opening a door, drive this far past it
    sweep_margin: float = 0.05  # doors: prefer standing this much beyond the leaf's sweep (+ robot radius)
    frontier_radius: float = 0.4  # explore ends within this distance of the frontier point ...
    frontier_seen_radius: float = 0.5  # ... or once no unexplored cell is left this close to it
    frontier_view_min: float = 0.6  # already standing on a frontier that stays open: look at it from at least this far ...
    frontier_view_max: float = 1.3  # ... and at most this far (the camera cannot see the floor at its feet)
    max_replans: int = 15  # re-plans per skill (path blocked in the map or a collision) before it gives up
    robot_radius: float = 0.25  # base radius: a collision is recorded this far ahead of the centre
    unexplored_cost: float = 5.0
    lethal_radius: float = 0.28  # cells nearer an obstacle are impassable (robot radius + half a cell)
    inflation_radius: float = 0.4  # cells nearer an obstacle are inflated (very expensive)
    inflation_cost: float = 100.0
    margin: float = 0.3  # extra clearance with a cost falling linearly to 0
    margin_cost: float = 4.0


class DefaultSkills:
    """The SkillExecutor of the paper's action set."""

    def __init__(self, config, context) -> None:
        self.cfg = config
        self.context = context
        self.cost_params = nav.CostParams.from_config(config)
        self.motion: Motion | None = None
        self.episode: EpisodeSpec | None = None
        # World (x, y) where the base collided with something the map does not show (an
        # unseen door leaf beside the robot): impassable for the rest of the episode.
        self.bumps: list[tuple[float, float]] = []

    # -- protocol ---------------------------------------------------------------------------
    def reset(self, episode: EpisodeSpec) -> SkillResult:
        sim = self.context.stage("simulator")
        mapper = self.context.stage("mapper")
        self.motion = Motion(sim, mapper, self.cfg.step_size, self.cfg.turn_step_deg, self.cfg.observe_every)
        self.episode = episode
        self.bumps = []
        log = self.motion.start()
        self.motion.observe()
        if self.cfg.look_around:
            self.motion.turn_full()
        return log.result("success", "looked around" if self.cfg.look_around else "observed")

    def execute(self, action: Action, scene_graph: SceneGraph) -> SkillResult:
        if self.motion is None:
            raise RuntimeError("skills.execute called before skills.reset")
        log = self.motion.start()
        if action.invalid_reason:
            return log.result("invalid_argument", action.invalid_reason)
        handler = {"navigate": self._navigate, "go_to_and_open": self._open, "close": self._close,
                   "explore": self._explore, "done": self._done}.get(action.name)
        if handler is None:
            return log.result("invalid_argument", f"unknown action {action.name!r}")
        status, reason = handler(action, scene_graph)
        return log.result(status, reason)

    # -- skills -----------------------------------------------------------------------------
    def _navigate(self, action: Action, sg: SceneGraph) -> tuple[str, str]:
        obj = sg.objects.get(action.target_id) if action.target_id is not None else None
        if obj is None:
            return "invalid_argument", f"no known object {action.object or action.target_id!r} to navigate to"
        ok, why = self._approach(obj.instance_id, obj.position[:2], self.cfg.navigate_radius,
                                 self.cfg.navigate_min_distance)
        return ("success", f"reached {obj.category}") if ok else ("failure", why)

    def _open(self, action: Action, sg: SceneGraph) -> tuple[str, str]:
        return self._articulate(action, sg, opening=True)

    def _close(self, action: Action, sg: SceneGraph) -> tuple[str, str]:
        return self._articulate(action, sg, opening=False)

    def _articulate(self, action: Action, sg: SceneGraph, opening: bool) -> tuple[str, str]:
        verb = "open" if opening else "close"
        obj = sg.objects.get(action.target_id) if action.target_id is not None else None
        door = sg.doors.get(action.target_id) if action.target_id is not None else None
        if obj is None and door is None:
            return "invalid_argument", f"no known object {action.object or action.target_id!r} to {verb}"
        iid = obj.instance_id if obj is not None else door.instance_id  # type: ignore[union-attr]
        category = obj.category if obj is not None else "door"
        is_door = (obj.kind == "door") if obj is not None else True
        state = obj.state if obj is not None else door.state  # type: ignore[union-attr]
        openable = obj.openable if obj is not None else True
        if not openable:
            return "invalid_argument", f"the {category} cannot be opened or closed"
        if opening and state == "open":
            return "invalid_argument", f"the {category} is already open"
        if not opening and state == "closed":
            return "invalid_argument", f"the {category} is already closed"
        xy = obj.position[:2] if obj is not None else door.position  # type: ignore[union-attr]
        side_normal = self._door_normal(iid) if is_door and opening else None
        if is_door:
            cone, cone_deg = side_normal, float(self.cfg.door_cone_deg)
        else:  # a container's front faces the room it was seen from: stand on the viewpoint side
            cone, cone_deg = self._viewpoint_direction(iid, xy), float(self.cfg.front_cone_deg)
        min_d = float(self.cfg.interact_min_distance) if not is_door else float(self.cfg.navigate_min_distance)
        ok, why = self._approach(iid, xy, self.cfg.interact_radius, min_d, cone=cone, cone_deg=cone_deg,
                                 one_sided=not is_door, sweep=is_door and opening)
        if not ok:
            return "failure", why
        motion = self.motion
        assert motion is not None
        done, reason = (motion.sim.open if opening else motion.sim.close)(iid)
        if not done and ("already open" in reason if opening else "already closed" in reason):
            motion.mapper.forget_instance(iid)  # the map's state was stale: look again
            motion.observe()
            return "success", f"the {category} was already {'open' if opening else 'closed'}"
        motion.interact(self.cfg.interaction_steps)
        if not done:
            motion.observe()
            return "failure", f"could not {verb} the {category}: {reason}"
        motion.mapper.forget_instance(iid)
        motion.log.state_changed = True
        motion.observe()
        if is_door and opening:
            passed, why = self._step_through(xy, side_normal)
            if not passed:
                return "success", f"opened the door; did not step through ({why})"
            return "success", "opened the door and stepped through"
        return "success", f"{'opened' if opening else 'closed'} the {category}"

    def _explore(self, action: Action, sg: SceneGraph) -> tuple[str, str]:
        point = self._frontier_point(action, sg)
        if isinstance(point, str):
            return "invalid_argument", point
        radius = float(self.cfg.frontier_radius)
        seen_r = float(self.cfg.frontier_seen_radius)
        state = self.motion.mapper.state  # type: ignore[union-attr]
        if not nav.unexplored_near(state, point, seen_r):
            return "invalid_argument", "that frontier is already explored"
        # explore(room) means the room's unexplored space: when the chosen frontier cannot be
        # reached (e.g. its medoid lies behind furniture), the room's other frontiers are
        # tried in order of path distance before the skill reports failure.
        why = "no path to the frontier"
        for candidate in [point] + self._other_frontiers(point, sg):
            if candidate is not point and not nav.unexplored_near(self.motion.mapper.state, candidate, seen_r):
                continue
            explored = {"early": False}

            def resolved(st: MapState, target=candidate, flag=explored) -> bool:
                done = not nav.unexplored_near(st, target, seen_r)
                flag["early"] |= done
                return done

            start = self.motion.pose.xy  # type: ignore[union-attr]
            ok, why = self._go(lambda st, cost, target=candidate: [nav.point_region(cost, target, radius)],
                               "the frontier", face=None, resolved=resolved)
            if not ok:
                continue
            if explored["early"]:
                return "success", "explored the frontier on the way"
            self._face_unexplored()
            stood_on_it = math.dist(start, self.motion.pose.xy) < 0.05  # type: ignore[union-attr]
            if stood_on_it and nav.unexplored_near(self.motion.mapper.state, candidate, seen_r) \
                    and self._look_at(candidate):
                return "success", "looked at the frontier from a step back"
            return "success", "reached the frontier"
        return "failure", why

    def _look_at(self, point) -> bool:
        """Step back to a spot that sees ``point`` and face it. Standing on a frontier does not
        always reveal it: the head camera cannot see the floor within ~0.4 m of the base, so
        the unexplored ring around a spot the robot turned on stays open until seen from afar."""
        lo, hi = float(self.cfg.frontier_view_min), float(self.cfg.frontier_view_max)
        ok, _ = self._go(lambda st, cost: [nav.goal_region(cost, st.occupancy, tuple(point), hi, None, lo)],
                         "a spot that sees the frontier", face=tuple(point))
        return ok and not nav.unexplored_near(self.motion.mapper.state, point, float(self.cfg.frontier_seen_radius))

    def _other_frontiers(self, point, sg: SceneGraph) -> list[tuple[float, float]]:
        """The other frontiers of the room that holds ``point``'s frontier, leading out first,
        each kind by path distance from the robot."""
        if not sg.frontiers:
            return []
        chosen = min(sg.frontiers, key=lambda f: math.dist(f.point, point))
        pose = self.motion.pose  # type: ignore[union-attr]
        others = [f for f in sg.frontiers if f.room_id == chosen.room_id and f is not chosen]
        others.sort(key=lambda f: (f.kind != "leading_out", sg.path_distance(pose.xy, f.point)))
        return [tuple(map(float, f.point)) for f in others]

    def _done(self, action: Action, sg: SceneGraph) -> tuple[str, str]:
        assert self.motion is not None and self.episode is not None
        accepted = set(self.episode.accepted_categories)
        seen = sorted({o.category for o in self.motion.mapper.state.objects.values() if o.category in accepted})
        if seen:
            return "success", f"the {seen[0]} has been seen"
        return "failure", f"no {self.episode.target} has been seen"

    # -- helpers ----------------------------------------------------------------------------
    def _frontier_point(self, action: Action, sg: SceneGraph) -> tuple[float, float] | str:
        """The frontier to drive to: by id, by point, or the room's nearest (leading out first)."""
        if action.target_id is not None:
            for f in sg.frontiers:
                if f.frontier_id == action.target_id:
                    return f.point
            if action.point is None:
                return f"no frontier with id {action.target_id}"
        if action.point is not None:
            return (float(action.point[0]), float(action.point[1]))
        room = sg.room_by_label(action.room) if action.room else None
        if room is None:
            return f"no room named {action.room!r}"
        pose = self.motion.pose  # type: ignore[union-attr]
        for kind in ("leading_out", "within_room"):
            options = sg.frontiers_in(room.room_id, kind)  # type: ignore[arg-type]
            if options:
                best = min(options, key=lambda f: sg.path_distance(pose.xy, f.point))
                return best.point
        return f"the {room.label} has no unexplored space"

    def _door_normal(self, iid: int) -> np.ndarray | None:
        state = self.motion.mapper.state  # type: ignore[union-attr]
        seen = state.objects.get(iid)
        if seen is None:
            return None
        axes = nav.footprint_axes(seen.footprint, state.frame)
        return None if axes is None else axes[1]

    def _viewpoint_direction(self, iid: int, xy) -> np.ndarray | None:
        seen = self.motion.mapper.state.objects.get(iid)  # type: ignore[union-attr]
        if seen is None:
            return None
        d = np.asarray(seen.viewpoint, dtype=float) - np.asarray(xy[:2], dtype=float)
        n = float(np.linalg.norm(d))
        return d / n if n > 1e-6 else None

    def _approach(self, iid: int, xy, radius: float, min_distance: float, cone=None, cone_deg: float = 90.0,
                  one_sided: bool = False, sweep: bool = False) -> tuple[bool, str]:
        """Drive into the region around an object (optionally within a cone around a
        direction; the whole region if the cone holds no free cell), then face it. With
        ``sweep`` (opening a door) the cells clear of the leaf's possible sweep come first:
        the hinge side is not visible, and a door that swings towards a robot standing in
        its sweep either fails or swings the other way, e.g. into a corridor it then closes."""

        def region(state: MapState, cost: nav.CostMap) -> np.ndarray:
            seen = state.objects.get(iid)
            fp = seen.footprint if seen is not None else None
            full = nav.object_region(cost, state.occupancy, tuple(xy), radius, fp, min_distance)
            if cone is None or not full.any():
                return [full]
            coned = nav.restrict_to_cone(full, state.frame, tuple(xy), cone, cone_deg, one_sided)
            out = [coned, full]
            if sweep and fp is not None:
                clear = nav.outside_door_sweep(coned, state.frame, fp,
                                               float(self.cfg.robot_radius) + float(self.cfg.sweep_margin))
                if clear is not None:
                    out.insert(0, clear)
            return out

        ok, why = self._go(region, "the object", face=xy)
        return ok, why

    def _step_through(self, door_xy, normal) -> tuple[bool, str]:
        """After opening a door: drive to a point past it, on the side away from the robot."""
        pose = self.motion.pose  # type: ignore[union-attr]
        centre = np.asarray(door_xy, dtype=float)
        if normal is None:
            normal = centre - np.array(pose.xy)
            if np.linalg.norm(normal) < 1e-6:
                return False, "door direction unknown"
            normal = normal / np.linalg.norm(normal)
            side = -1.0
        else:
            side = float(np.sign(np.dot(np.array(pose.xy) - centre, normal)) or 1.0)
        goal = tuple(centre - side * normal * float(self.cfg.door_step_through))
        return self._go(lambda st, cost: [nav.point_region(cost, goal, float(self.cfg.frontier_radius))],
                        "the far side of the door", face=None)

    def _face_unexplored(self) -> None:
        """Turn towards the unexplored cells near the robot, so the frame looks into new space."""
        motion = self.motion
        assert motion is not None
        state = motion.mapper.state
        pose = motion.pose
        frame = state.frame
        r = int(math.ceil(2.0 / frame.cell_size))
        c = frame.to_cell(pose.xy)
        i0, j0 = max(0, c[0] - r), max(0, c[1] - r)
        window = state.occupancy[i0:c[0] + r + 1, j0:c[1] + r + 1]
        cells = np.argwhere(window == UNEXPLORED) + [i0, j0]
        if len(cells) == 0:
            return
        d = frame.to_world(cells).mean(axis=0) - np.array(pose.xy)
        if np.hypot(*d) > 1e-6:
            motion.turn_to(math.atan2(d[1], d[0]))
            motion.observe()

    def _go(self, make_regions, what: str, face, resolved=None) -> tuple[bool, str]:
        """Drive into the first reachable of ``make_regions(state, cost)`` (boolean masks in
        order of preference), re-planning when the map shows the path blocked or a move
        collides. ``resolved(state)``, checked at every frame, ends the drive early with
        success (e.g. a frontier that has been seen into). Faces ``face`` on arrival."""
        motion = self.motion
        assert motion is not None
        bumps = self.bumps
        why = f"no path to {what}"
        for _ in range(int(self.cfg.max_replans) + 1):
            state = motion.mapper.state
            if resolved is not None and resolved(state):
                return True, ""
            cost = nav.cost_map_of(state, self.cost_params)
            self._add_bumps(cost, bumps)
            regions = [r for r in make_regions(state, cost) if r.any()]
            if not regions:
                return False, f"no free place to stand near {what}"
            start = tuple(state.frame.to_cell(motion.pose.xy))
            if state.frame.contains(np.array(start)) and any(r[start] for r in regions):
                if face is not None:
                    self._face(face)
                return True, ""
            found = None
            for region in regions:
                found = nav.path_to_region(cost, start, region)
                if found is not None:
                    break
            if found is None:
                return False, f"no path to {what}"
            cells, _ = found
            points = state.frame.to_world(nav.shortcut(cells, cost)[1:])
            outcome = self._follow(points, resolved)
            if outcome == "resolved":
                return True, ""
            if outcome == "blocked":  # something unmapped touches the base's front edge
                p = motion.pose
                ahead = float(self.cfg.robot_radius) + motion.step_size
                bumps.append((p.x + ahead * math.cos(p.yaw), p.y + ahead * math.sin(p.yaw)))
                why = f"could not reach {what}: the way is blocked"
        return False, f"{why} after {self.cfg.max_replans} re-plans"

    def _add_bumps(self, cost: nav.CostMap, bumps: list[tuple[float, float]]) -> None:
        if not bumps:
            return
        cells = cost.frame.to_cell(np.array(bumps))
        r = max(1, int(round(0.1 / cost.frame.cell_size)))
        for ci, cj in cells:
            i0, j0 = max(0, ci - r), max(0, cj - r)
            cost.weights[i0:ci + r + 1, j0:cj + r + 1] = np.inf
            cost.clearance[i0:ci + r + 1, j0:cj + r + 1] = 0.0

    def _follow(self, points: np.ndarray, resolved=None) -> str:
        """Drive through world waypoints: ``"arrived"``, ``"blocked"``, ``"interrupted"``
        (the map shows the rest of the path blocked) or ``"resolved"``."""
        motion = self.motion
        assert motion is not None
        remaining = [np.asarray(p) for p in points]
        flag = {"resolved": False}

        def check() -> bool:
            state = motion.mapper.state
            if resolved is not None and resolved(state):
                flag["resolved"] = True
                return True
            here = np.array(motion.pose.xy)
            chain = [here] + remaining
            cells = [nav.segment_cells(*state.frame.to_cell(np.stack([a, b]))) for a, b in zip(chain, chain[1:])]
            if not cells:
                return False
            c = np.concatenate(cells)
            c = c[state.frame.contains(c)]
            hit = state.occupancy[c[:, 0], c[:, 1]] == OCCUPIED
            return bool(hit[1:].any())  # the robot's own cell never blocks

        while remaining:
            outcome = motion.drive_to(remaining[0], on_frame=check)
            if flag["resolved"]:
                return "resolved"
            if outcome != "arrived":
                return outcome
            remaining.pop(0)
        motion.observe()
        return "arrived"

    def _face(self, xy) -> None:
        motion = self.motion
        assert motion is not None
        p = motion.pose
        d = np.asarray(xy[:2], dtype=float) - np.array(p.xy)
        if np.hypot(*d) > 1e-6:
            motion.turn_to(math.atan2(d[1], d[0]))
        motion.observe()


@hookimpl
def momallm_skill_executors():
    return [StageImpl(name="default", factory=DefaultSkills, schema=DefaultSkillsConfig,
                      description="A*-driven navigate / open / close / explore / done with step accounting")]
