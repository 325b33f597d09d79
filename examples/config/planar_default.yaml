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

map:
  normal_radius: 0.05           # m, PCA neighbourhood of the grid map's line normals
  lookup_resolution: 0.01       # m, cell of the precomputed nearest-neighbour grid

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

recovery_validation:
  min_inlier_ratio: 0.6
  max_inlier_rmse: 0.03
  max_correction_translation: 3.0
  max_correction_rotation_deg: 90.0

escalation:
  recovery_min_failures: 1             # recovery right after the first rejection
  recovery_min_time_without_pose: 0.0  # s
  lost_after_failures: 25
  lost_after_time: 5.0                 # s
  max_odometry_translation: 1.0        # m per update; more is an odometry jump
  max_odometry_rotation_deg: 90.0
