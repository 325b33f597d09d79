# 6 DoF SLAM from a depth camera (drl_localize_3d --slam --config examples/config/spatial_slam.yaml):
# the keys that differ from spatial_default.yaml, where every key is explained; the rest keep
# their defaults. docs/map_update.md ("SLAM (no map)") gives the measurements behind them.

preprocessing:
  max_points: 5000              # the map grows from the registered (sampled) clouds: more points
                                # make new parts of the map denser (ASL arena: 7.9 mm mean error
                                # over five runs against 9.1 mm with 2000)

tracking_validation:
  max_inlier_rmse: 0.035        # m: a map built from depth frames carries their noise (~25 mm
                                # inlier RMSE at 3 - 4 m, the default bound)
recovery_validation:
  max_inlier_rmse: 0.035

map_update:
  mode: points-outliers         # DRL's SLAM integration: returns far from the map become points
  merge_limit: 100              # returns near a point are averaged into it: the map converges to
                                # the surface (built-map error p95 31 mm against 43 mm without)
