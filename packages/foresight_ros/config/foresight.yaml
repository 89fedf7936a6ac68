# Defaults of every Foresight node: the launch file's params_file (pass by hand with
# --ros-args --params-file config/foresight.yaml). "/**/<node>" matches the node in any namespace
# (/robot1/executive too); projection worker w<N> is the node projection_world_w<N>.
/**/executive:
  ros__parameters:
    scenario: breakfast          # scenario name (foresight_world) or path to a YAML file
    projection_runs: 4           # runs per with_projected_task_tree (the paper: 4); 0 = off; settable at run time
    projection_workers: [w0]     # names of the projection_world workers to use
    cost_function: pick_best_parameters_by_distance
    seed: 0
    request_timeout: 10.0        # s; a backend that does not answer in time fails the goal; settable at run time
    recording: ""                # the session's recording (a bag directory), reported in results
    candidate_order: sampled     # arm and grasp candidates: sampled (seeded random, the paper's baseline) or fixed
    projection_rule: best-run    # best-run (the paper) | robust (most likely to succeed over the belief samples)
    belief_samples: 1            # M belief samples per candidate, the nominal belief included; 1 = the paper
    reprojections: 0             # re-projections per segment after a chosen parameterization failed; 0 = off
    projection_fallback: online  # no projection run succeeded: online (the paper) | widen (project again, reach margin off) | evidence (widen, then few real attempts)
    localization_xy_sigma: 0.01  # m; the base pose covariance the robot assumes (the mismatch model's localization σ)
    localization_yaw_sigma: 0.008727  # rad (0.5°)
    belief_scene: true           # publish /executive/belief_scene (believed robot, objects with uncertainty)
    use_sim_time: false
/**/projection_world_w0:
  ros__parameters:
    scenario: breakfast
    worker: w0                   # serves projection/<worker>/... (in the node's namespace)
    reach_margin: 0.015          # m the base may be off while a waypoint counts as reachable (1.5 σ of the base error); 0 = off
    projection_scene: true       # publish each run's key frames as ghosts on /projection/<worker>/scene
    use_sim_time: false
/**/projection_world_w1:        # the demo's second worker (add a section per further worker)
  ros__parameters:
    scenario: breakfast
    worker: w1
    reach_margin: 0.015
    projection_scene: true
    use_sim_time: false
/**/pr2_motion:
  ros__parameters:
    scenario: breakfast
    seed: 0                      # seed of the reality stand-in's noise and map error
    reality: mismatch            # ideal | noise | mismatch (foresight_world README, "Reality")
    layout_seed: -1              # -1: the scenario's own layout; else its random layout of this seed
    real_time_factor: 0.0        # 0 = as fast as possible; 1 = the robot's own pace
    reality_scene: true          # publish /reality/scene (true robot, furniture, objects)
    use_sim_time: false
/**/robot_state_publisher:
  ros__parameters:
    urdf_file: ""                # URDF whose joints go on /tf and /tf_static; "": the shipped PR2 (pr2_motion's)
    use_sim_time: false
/**/perception_stub:
  ros__parameters:
    scenario: breakfast
    seed: 0                      # seed of the perception noise
    reality: mismatch            # ideal: no noise; noise: flips redrawn; mismatch: flips persist per viewpoint
    request_timeout: 5.0         # s the stand-in may take for its ground truth
    use_sim_time: false
/**/viewer:
  ros__parameters:
    host: 127.0.0.1              # the Foxglove WebSocket binds loopback only (no authentication)
    port: 8765                   # 0 = any free port (the log says which)
    discovery_period: 1.0        # s between looks for new topics (workers' scenes appear as they do)
    use_sim_time: false
