# Every parameter of the 6 DoF pipeline with its default value (drl/config/spatial_config.hpp).
# drl_localize_3d --config FILE reads a file like this one; keys left out keep their defaults
# and an unknown or misspelt key is an error. docs/localization_6dof.md explains the choices.

preprocessing:                  # sensor cloud (paper section 2.2), one fused pass
  min_range: 0.0                # m from the sensor origin (sensor frame)
  max_range: 1.0e9
  stride: 5                     # keep every 5th point of the frame before voxelising
  crop: false                   # crop box in the base frame
  crop_negative: false          # true: drop what is inside the box
  crop_min: [-1.0e9, -1.0e9, -1.0e9]
  crop_max: [1.0e9, 1.0e9, 1.0e9]
  voxel_size: 0.04              # m, voxel centroids
  max_points: 2000              # seeded random sample of the centroids
  seed: 42
  max_update_time: 0.0          # s: time budget per update; > 0 adapts the sample size between
                                # min_points and max_points to the measured cost per point so
                                # the update's p95 stays within it (0: always max_points)
  min_points: 50                # fewest points the time budget samples down to

map:
  mls_radius: 0.0               # m, MLS smoothing of the map's points first (3-5 x their spacing); 0 = off
  mls_polynomial_order: 2       # 0 = local plane, 2 = quadratic surface
  voxel_size: 0.0               # m, map downsampling; 0 keeps the file's points and normals
  normal_neighbours: 16         # PCA normals when the map file has none
  search_resolution: 0.02       # m, voxel of the precomputed nearest-point hash
  cache: ""                     # prepared map's cache file: "" = next to the map (MAP.ply.drlcache), none = no cache

tracking:                       # stage 1 (paper section 2.4)
  objective: point_to_plane     # point_to_plane | point_to_point
  max_correspondence_distance: 0.15
  max_iterations: 30
  translation_epsilon: 1.0e-4   # m
  rotation_epsilon_deg: 0.00573
  relative_error_epsilon: 1.0e-6
  max_time: 0.05                # s
  min_correspondences: 20
  kernel: huber                 # none | huber | cauchy | tukey
  kernel_scale: 0.02            # m
  min_information_ratio: 0.003  # below: Degenerate (e.g. only the floor in view)

recovery:                       # stage 2: wider search, more iterations
  objective: point_to_plane
  max_correspondence_distance: 0.25
  max_iterations: 80
  translation_epsilon: 1.0e-4
  rotation_epsilon_deg: 0.00573
  relative_error_epsilon: 1.0e-6
  max_time: 0.1
  min_correspondences: 20
  kernel: huber
  kernel_scale: 0.03
  min_information_ratio: 0.01

tracking_validation:            # paper section 2.5
  inlier_distance: 0.04         # m
  min_points: 100
  min_inlier_ratio: 0.6
  max_inlier_rmse: 0.025        # m
  angular_sectors: 16           # azimuth sectors (a camera's wedge: coverage checks are off)
  min_inlier_angular_coverage: 0.0
  max_outlier_angular_dominance: 1.0
  max_correction_translation: 0.1   # m versus the guess
  max_correction_rotation_deg: 5.0
  max_translation_from_last: 1.0e9
  max_rotation_from_last_deg: 1.0e9
  max_free_space_violation_ratio: 1.0  # free-space check (planar_default.yaml); off in 6 DoF
  max_free_space_crossing_ratio: 1.0
  free_space_beams: 64
  free_space_clearance: 0.0
  free_space_end_margin: 0.0

recovery_validation:
  inlier_distance: 0.04
  min_points: 100
  min_inlier_ratio: 0.7
  max_inlier_rmse: 0.02
  angular_sectors: 16
  min_inlier_angular_coverage: 0.0
  max_outlier_angular_dominance: 1.0
  max_correction_translation: 0.5
  max_correction_rotation_deg: 30.0
  max_translation_from_last: 1.0e9
  max_rotation_from_last_deg: 1.0e9
  max_free_space_violation_ratio: 1.0  # free-space check (planar_default.yaml); off in 6 DoF
  max_free_space_crossing_ratio: 1.0
  free_space_beams: 64
  free_space_clearance: 0.0
  free_space_end_margin: 0.0

reacquisition:                  # stage 3 while lost: orientations around the last pose
  max_yaw_deg: 60.0             # offsets in [-60, 60] deg about the camera's up axis
  yaw_steps: 17
  max_pitch_deg: 30.0
  pitch_steps: 9
  sample_points: 200            # subsample scored per orientation
  score_distance: 0.15          # m
  min_score: 0.3                # fraction of sampled points near the map
  max_hypotheses: 4             # refined with the recovery ICP, best validated one kept
  min_separation_deg: 10.0

reacquisition_validation:       # for re-acquired poses (the Localizer's global_validation)
  inlier_distance: 0.04
  min_points: 100
  min_inlier_ratio: 0.7
  max_inlier_rmse: 0.02
  angular_sectors: 16
  min_inlier_angular_coverage: 0.0
  max_outlier_angular_dominance: 1.0
  max_correction_translation: 1.0e9
  max_correction_rotation_deg: 1.0e9
  max_translation_from_last: 1.0e9
  max_rotation_from_last_deg: 1.0e9
  max_free_space_violation_ratio: 1.0  # free-space check (planar_default.yaml); off in 6 DoF
  max_free_space_crossing_ratio: 1.0
  free_space_beams: 64
  free_space_clearance: 0.0
  free_space_end_margin: 0.0

escalation:
  recovery_min_failures: 1
  recovery_min_time_without_pose: 0.0
  lost_after_failures: 10
  lost_after_time: 2.0
  max_odometry_translation: 1.0
  max_odometry_rotation_deg: 90.0
  max_odometry_speed: 3.0
  max_odometry_angular_speed_deg: 180.0
  max_time_backwards: 1.0

covariance:                     # UpdateReport::covariance, the amcl_pose covariance of the node
  inflation: 2.5                # x rmse^2 * information^-1, measured against ground truth (docs/reliability.md)

map_update:                     # paper section 2.6, docs/map_update.md: the map follows the world
  mode: none                    # none | points-full | points-inliers | points-outliers | occupancy
  min_interval: 0.0             # s between map updates (0: every accepted pose)
  min_translation: 0.0          # m moved since the last update (0: no limit)
  min_rotation_deg: 0.0         # turned since the last update (0: no limit)
  # points-*: DRL's point integration; a new point per voxel, so loops do not grow the map
  voxel_size: 0.02              # m, de-duplication voxel: one new point per voxel
  inlier_distance: 0.05         # m, a cloud point nearer than this to the map is an inlier
  normal_radius: 0.1            # m, neighbourhood of a new point's normal (also occupancy)
  merge_limit: 0                # returns near a map point averaged into it, up to this many; 0 = off
                                # (SLAM: ~100 makes the built map converge under range noise)
  # occupancy: log-odds voxels, rays clear free space (OctoMap's sensor model, DRL's values)
  resolution: 0.05              # m, occupancy voxel
  hit: 0.6                      # probability of a voxel holding a return
  miss: 0.45                    # probability of a voxel a ray crosses
  clamp_min: 0.07
  clamp_max: 0.99
  occupied_threshold: 0.7
  map_occupied: 0.75            # the loaded map's voxels (cleared after 2 misses)
  map_free: 0.3                 # (3 DoF maps only: a point map has no free space)
  max_range: 0.0                # m, returns beyond this only clear their ray (0: no limit)
  clear_margin: 0.0             # m kept before each return (0: one voxel)
  clear_width: 0.5              # voxels: a ray clears voxels it passes this close to the centre
  ray_rules: drl                # drl | octomap (OcTree::insertPointCloud's map; no clear_width, clear_margin)
