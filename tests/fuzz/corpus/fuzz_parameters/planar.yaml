tracking:
  max_iterations: 30
  max_correspondence_distance: 0.5
tracking_validation:
  inlier_distance: 0.05
  min_inlier_ratio: 0.6
  max_inlier_rmse: 0.03
global:
  method: branch_and_bound
  branch_and_bound:
    angular_step: 0.0174533
map:
  lookup_resolution: 0.02
  cache: none
map_update:
  mode: none
