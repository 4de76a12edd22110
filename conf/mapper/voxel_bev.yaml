# Voxel map -> three-state BEV (plugins/mapper/voxel_bev.py). Lengths in metres.
defaults:
  - voxel_bev_schema
  - _self_
impl: voxel_bev
voxel_size: 0.075         # voxel edge = BEV cell size
floor_tolerance: 0.05     # depth points lower than this are floor (free evidence)
band_top: 1.0             # voxels between floor_tolerance and this height make a cell occupied
max_height: 2.5           # points higher than this are not stored
max_depth: 5.0            # depth beyond this is ignored (also capped by the camera's far plane)
free_ray_height: 0.15     # a camera ray crossing a column lower than this frees its floor
min_pixels: 50            # an instance is seen with more valid-depth pixels than this in a frame ...
min_pixels_small: 1       # ... or at least this many pixels for the kinds below
small_kinds: [object]     # kinds that count as very small objects
robot_radius: 0.25        # cells under the robot base are free
initial_extent: 16.0      # side of the initial square grid around the start (it grows as needed)
grow_margin: 4.0          # how far past a new out-of-grid column the grid grows
frontier_min_size: 5      # cells; smaller frontier clusters are dropped
