# Every parameter of the 3 DoF pipeline with its default value (drl/config/planar_config.hpp).
# drl_localize --config FILE reads a file like this one; keys left out keep their defaults and
# an unknown or misspelt key is an error.

assembly:                       # laser scan -> cloud (drl/sensors/scan_assembler.hpp)
  deskew: true                  # each beam with the sensor pose at its own time
  deskew_knot_interval: 0.005   # s between exact transform lookups; 0 = one lookup per beam
  min_range: 0.0                # m, user cut-offs on top of the scan's own limits
  max_range: .inf
  range_min_margin: 0.0         # m, drop r <= range_min + margin
  range_max_margin: 0.0         # m, drop r >= range_max - margin

preprocessing:                  # sensor cloud (paper section 2.2)
  min_range: 0.0
  max_range: 1.0e9
  voxel_size: 0.02              # m
  max_points: 500               # random sample (the paper's tests use 500 / 250 / 125)
  seed: 42
  max_update_time: 0.0          # s: time budget per update; > 0 adapts the sample size between
                                # min_points and max_points to the measured cost per point so
                                # the update's p95 stays within it (0: always max_points)
  min_points: 50                # fewest points the time budget samples down to

map:
  normal_radius: 0.05           # m, PCA neighbourhood of the grid map's line normals
  lookup_resolution: 0.01       # m, cell of the precomputed nearest-neighbour grid
  max_occupied_fraction: 0.5    # refuse a map with more occupied than this of its known cells (inverted?); 1 = off
  cache: ""                     # prepared map's cache file: "" = next to the map (MAP.yaml.drlcache), none = no cache

tracking:                       # stage 1 (paper section 2.4)
  objective: point_to_line      # point_to_line | point_to_point
  max_correspondence_distance: 0.3
  max_iterations: 30
  translation_epsilon: 1.0e-5   # m
  rotation_epsilon_deg: 0.000573
  relative_error_epsilon: 1.0e-6
  max_time: 0.05                # s
  min_correspondences: 10
  kernel: huber                 # none | huber | cauchy | tukey
  kernel_scale: 0.05            # m

recovery:                       # stage 2: wider search, more iterations, more time
  objective: point_to_point
  max_correspondence_distance: 1.5
  max_iterations: 150
  max_time: 0.2

tracking_validation:            # paper section 2.5
  inlier_distance: 0.05         # m
  min_points: 10
  min_inlier_ratio: 0.5
  max_inlier_rmse: 0.05         # m
  angular_sectors: 16
  min_inlier_angular_coverage: 0.0
  max_outlier_angular_dominance: 1.0
  max_correction_translation: 0.2   # m versus the odometry guess
  max_correction_rotation_deg: 10.0
  max_translation_from_last: 1.0e9  # m versus the last accepted pose
  max_rotation_from_last_deg: 1.0e9
  # free space (not in DRL): beams that see through the map into space it does not hold (all
  # beams when the laser is on the map); a wrong pose against a dense, inverted or foreign map
  # passes the inlier checks, not this
  max_free_space_violation_ratio: 0.15  # [0, 1] of the checked beams; 1 = off (every stage)
  max_free_space_crossing_ratio: 1.0    # beams passing any mapped structure (also ending on the
                                        # map behind it: a removed box); for static worlds
  free_space_beams: 64          # beams checked per validation, evenly strided over the scan
  free_space_clearance: 0.0     # m a beam keeps from map points; 0 = inlier_distance / 2
  free_space_end_margin: 0.0    # m before the end point not checked; 0 = 2 x inlier_distance

recovery_validation:
  min_inlier_ratio: 0.6
  max_inlier_rmse: 0.03
  max_correction_translation: 3.0
  max_correction_rotation_deg: 90.0

escalation:
  recovery_min_failures: 1             # recovery right after the first rejection
  recovery_min_time_without_pose: 0.0  # s
  lost_after_failures: 10
  lost_after_time: 2.0                 # s
  max_odometry_translation: 1.0        # m per update; more is an odometry jump
  max_odometry_rotation_deg: 90.0
  max_odometry_speed: 3.0              # m/s: after a gap in the scans, a longer delta is a jump only if faster
  max_odometry_angular_speed_deg: 180.0
  max_time_backwards: 1.0              # s: an older stamp is ignored; older still, the clock was reset

covariance:                     # UpdateReport::covariance, the amcl_pose covariance of the node
  inflation: 4.0                # x rmse^2 * information^-1, measured against ground truth (docs/reliability.md)

global_validation:              # the global stage's refined hypotheses (no prior to compare with)
  min_inlier_ratio: 0.6
  max_correction_translation: 1.0e9
  max_correction_rotation_deg: 1.0e9

global:                         # paper section 2.3: start without a pose, relocalize when lost
  method: branch_and_bound      # branch_and_bound | features | none
  refinement: tracking          # registration that refines each hypothesis: tracking | recovery
  min_ratio_over_rival: 1.2     # accept only if best / best distinct rival inlier ratio >= this
  same_pose_translation: 0.1    # m, refined hypotheses closer than this and ...
  same_pose_rotation_deg: 3.0   # ... this are one hypothesis
  min_ratio_over_mirrored: 1.0  # global and recovery results must fit better than the scan
                                # mirrored does (a mirrored laser); 0 = off
  feature_cache: ""             # features: "" = MAP.features next to the map, none = memory only
  branch_and_bound:             # drl/global/branch_and_bound_2d.hpp (Olson 2009, Hess 2016)
    resolution: 0.05            # m, search lattice and likelihood grid cell
    sigma: 0.0                  # m, likelihood Gaussian; 0 = resolution
    levels: 7                   # precomputation grids; roots cover 2^(levels-1) cells
    rotation_group_levels: 5    # roots hold 2^5 rotations, bounded together; 0 = one each
    angular_step_deg: 0.0       # 0 = from the farthest scan point, one cell per step
    max_points: 100             # scan points the search scores
    max_range: 1.0e9            # m
    min_points: 10
    min_score: 0.3
    relative_score: 0.75        # keep distinct hypotheses scoring >= this x the best
    max_hypotheses: 8
    nms_translation: 0.5        # m, distinct hypotheses are at least this far apart ...
    nms_rotation_deg: 10.0      # ... or this much rotated

map_update:                     # paper section 2.6, docs/map_update.md: the map follows the world
  mode: none                    # none | points-full | points-inliers | points-outliers | occupancy
  min_interval: 0.0             # s between map updates (0: every accepted pose)
  min_translation: 0.0          # m moved since the last update (0: no limit)
  min_rotation_deg: 0.0         # turned since the last update (0: no limit)
  # points-*: DRL's point integration; a new point per voxel, so loops do not grow the map
  voxel_size: 0.02              # m, de-duplication voxel
  inlier_distance: 0.05         # m, a scan point nearer than this to the map is an inlier
  normal_radius: 0.1            # m, neighbourhood of a new point's normal
  merge_limit: 0                # returns near a map point averaged into it, up to this many; 0 = off
                                # (SLAM: ~100 makes the built map converge under range noise)
  # occupancy: log-odds per grid cell, rays clear free space (OctoMap's sensor model,
  # DRL's values)
  hit: 0.6                      # probability of a cell holding a return
  miss: 0.45                    # probability of a cell a ray crosses
  clamp_min: 0.07
  clamp_max: 0.99
  occupied_threshold: 0.7
  map_occupied: 0.75            # the loaded map's occupied cells (cleared after 2 misses)
  map_free: 0.3                 # its free cells (occupied after 5 hits)
  max_range: 0.0                # m, returns beyond this only clear their ray (0: no limit)
  clear_margin: 0.0             # m kept before each return (0: one cell)
  clear_width: 0.5              # cells: a ray clears cells it passes this close to the centre
  grow: false                   # extend the grid where rays leave it (drl_localize --slam: on)
  slam_resolution: 0.01         # m, cells of the map drl_localize --slam builds (13 bytes each)
  no_return_range: 0.0          # m, beams with no return (inf / range_max) clear this far; 0 = off
