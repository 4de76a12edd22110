# Headless pybullet apartments (plugins/simulator/pybullet.py). Metres, degrees, pixels.
defaults:
  - pybullet_schema
  - _self_
impl: pybullet
renderer: tiny              # tiny | egl | auto (auto takes EGL only on a hardware GL driver; EGL is probed in a child process)
width: 128                  # image width in pixels (128: 3.4x faster than 256 here, see benchmarks/bench_simulator.py)
height: 128                 # image height in pixels (the paper used 256x256: set both to 256 for its pixel thresholds)
vfov_deg: 120.0             # vertical field of view (the paper's wide FOV); fx = fy
near: 0.05                  # near render plane and smallest valid depth, m
depth_far: 5.0              # depth beyond this is invalid (0), as in the paper, m
render_far: 30.0            # far render plane; RGB shows geometry up to here, m
camera_height: 1.1          # optical centre above the floor, m
camera_pitch_deg: -10.0     # camera pitch; negative looks down
segment_beyond_far: false   # keep instance/semantic labels where depth is invalid (default: cleared to -1)
robot_radius: 0.25          # base cylinder radius, m
robot_height: 1.3           # base collision height, m
reach_distance: 1.8         # max distance from the base centre to a door leaf / container front to open or close it, m
facing_tolerance_deg: 60.0  # max angle between the heading and the direction to what is opened or closed
door_open_angle_deg: 90.0   # open limit of room doors and cabinet doors
drawer_extension: 0.9       # an open drawer slides out this share of its inner depth
layout_seed: 0              # layout generator seed (separate from the root seed, so episode seeds keep the scenes)
occupancy_cell: 0.075       # ground-truth BEV cell, m
occupancy_zmin: 0.05        # ground-truth occupancy height band above the floor: lower end, m
occupancy_zmax: 1.0         # upper end, m (matches mapper=voxel_bev; keep below the 2.05 m door lintels)
approach_radius: 1.0        # a target counts as reached from within this distance (in its room), m
max_start_draws: 400        # start-pose draws per wanted episode before sampling gives up
