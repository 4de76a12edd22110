# Skills on the BEV map (plugins/skills/default.py). Metres, degrees, costs per cell (free = 1).
defaults:
  - default_schema
  - _self_
impl: default
step_size: 0.1              # forward distance of one low-level step
turn_step_deg: 10.0         # rotation of one low-level step
interaction_steps: 30       # low-level steps charged per open or close
observe_every: 3            # render + map update every this many motion steps (and whenever the robot stops)
look_around: true           # at episode start, turn a full circle (36 steps) to perceive
navigate_radius: 1.5        # navigate stops within this distance of the object ...
navigate_min_distance: 0.4  # ... and no closer than this
interact_radius: 1.4        # pre-grasp pose for open/close within this distance ...
interact_min_distance: 0.8  # ... and no closer, so a swinging container front misses the base
door_cone_deg: 50.0         # doors: stand within this angle of the door's normal
front_cone_deg: 60.0        # containers: stand within this angle of the side they were seen from
door_step_through: 1.0      # after opening a door, drive this far past it
sweep_margin: 0.05          # doors: first try to stand this far beyond the leaf's possible sweep (plus robot_radius)
frontier_radius: 0.4        # explore stops within this distance of the frontier point ...
frontier_seen_radius: 0.5   # ... or as soon as no unexplored cell is left this close to it
frontier_view_min: 0.6      # already standing on a frontier that stays open: look at it from at least this far ...
frontier_view_max: 1.3      # ... and at most this far (the camera cannot see the floor at its feet)
max_replans: 15             # re-plans per skill (path blocked in the map, or a collision) before giving up
robot_radius: 0.25          # base radius: where a collision is recorded ahead of the centre
unexplored_cost: 5.0        # cost of an unexplored cell
lethal_radius: 0.28         # cells closer than this to an obstacle are impassable (robot radius + half a cell)
inflation_radius: 0.4       # cells closer than this to an obstacle are inflated
inflation_cost: 100.0       # cost of an inflated cell (very expensive, still passable)
margin: 0.3                 # beyond the inflation, extra clearance cost over this width ...
margin_cost: 4.0            # ... falling linearly from this value to 0
