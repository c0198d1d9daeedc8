# OccamView episode config: every setting with its default and meaning.
method: "geometric"  # view selector: geometric = ActiveGAMER's argmax IG_geo, eq. 2 | occamview = proxy coverage on the geo-floor, eq. 9-15 | random = uniform over the pool, from the episode seed | nearest = the candidate closest to the camera, ties by pool key | ac-only = argmax AC of eq. 9 over the whole pool, OccamView's fallbacks
planner: "rrt"  # path planner: rrt = ActiveGAMER's RRT, the rrt.* settings | astar = clearance-aware A* over voxel centres, the rrt.* collision rule
budgets: [40, 80, 120, 160, 200]  # frame budgets evaluated; one run goes to the largest
seed: 0  # seed of every random choice (keyframe window, RRT samples)
num_threads: 0  # OpenMP threads of every module; 0 = OpenMP default. Results do not depend on it
width: 300  # sensor width, px (docs/backbone.md §1 CPU deviation: 300 = a quarter of ActiveGAMER's 1200)
height: 170  # sensor height, px (170; ActiveGAMER 680)
hfov_deg: 90.0  # horizontal field of view, degrees (ActiveGAMER 90)
mapping_every: 5  # map and grid update at frame 0, when (t+1) % this == 0, and at planning frames
keyframe_every: 5  # a keyframe every this many frames (frame 0 included, planning frames never)
post_refine_iterations: 60  # mapping iterations on stored keyframes per frame once the last stage's pool is empty (ActiveGAMER: 60)
look_around_turns: 4  # deviation: when the pool is empty, turn in place up to this many times before it counts as dry
look_around_deg: 90.0  # angle of one look-around turn (about world z, max_rotation per frame)
save_maps: true  # write map_fB.ply (Inria 3DGS PLY) at each budget
save_labels: true  # write coverage_fB.ply (GT points covered / missing) at each budget
grid:
  voxel_size_m: 0.05  # occupancy voxel edge
  margin_m: 0.0  # grid margin around the scene bounds
  surface_dist_m: 0.5  # free when d − z > this (0.5 rooms, 0.3 large homes)
  occupied_band_m: 0.05  # occupied when |d − z| < this
  shell: activegamer  # the layer in front of surfaces: activegamer (stays unknown) | resolve (free-near-surface)
  integrator: projective  # projective (ActiveGAMER's voxel projection) | raycast (3D DDA, same labels)
mapper:
  iterations: 15  # optimisation iterations per mapping call
  window_pixels: 1600  # valid-depth pixels sampled for the keyframe overlap test
  window_random_keyframes: 30  # overlapping keyframes kept at random (+ last + current)
  overlap_border_px: 20  # border of a keyframe ignored in the overlap test
  densify_downscale: 2  # densification image = every n-th pixel (2: half resolution)
  densify_silhouette: 0.5  # add Gaussians where S < this
  densify_depth_factor: 50.0  # … or where D̂ > D and |D − D̂| > factor · median
  initial_opacity: 0.5  # opacity of new Gaussians
  prune_opacity: 0.005  # prune opacity below this
  prune_scale_factor: 0.1  # prune scale above this · scene radius
  lr_means: 1e-04  # Adam learning rate, means
  lr_rgb: 0.0025  # Adam learning rate, colours
  lr_opacity: 0.05  # Adam learning rate, opacity logits
  lr_log_scale: 0.001  # Adam learning rate, log-scales
  loss:
    color: 0.5  # weight of the colour term
    ssim_lambda: 0.2  # share of (1 − SSIM) in the colour term
    depth: 1.0  # weight of the masked L1 depth term
  raster:
    near_m: 0.2  # Gaussians with view z ≤ this are culled
    alpha_max: 0.99  # α = min(alpha_max, o·G)
    alpha_min: 0.00392156862745098  # skip α below this
    t_min: 1e-04  # stop compositing when T falls below this
    sigma_extent: 3.0  # footprint radius in standard deviations
    dilation_px2: 0.3  # EWA low-pass added to the 2D covariance, px²
candidates:
  stages: [{lattice_m: 1.0, heights_m: [1.5], views: 5}, {lattice_m: 0.5, heights_m: [1.0, 1.9], views: 15}]  # coarse-to-fine lattice stages: lattice_m, heights_m above each floor, views per location
  floor_levels_z_m: [0.0]  # floor heights of the levels (used when floor_levels_from_scene is false)
  prune_fraction: 0.005  # drop candidates with IG below this share of the IG render's pixels
floor_levels_from_scene: true  # take the floor levels from the scene's rooms (bounds' z-min without rooms)
info_gain:
  downscale: 4  # IG render = sensor / this in each axis (4: 43×75)
rrt:
  node_step_voxels: 2.0  # RRT nodes every this many voxels along an extension
  max_extension_voxels: 20.0  # one extension goes at most this far
  max_iterations: 4000  # then the target is unreachable and leaves the pool
  clearance_m: 0.05  # minimum distance to any OCC/UNK voxel box
  check_step_voxels: 0.4  # segment collision sampling step
  start_unknown_exempt_m: 0.15  # UNK within this of the start does not block
smoother:
  max_step_m: 0.1  # ≤ this translation per frame
  max_rotation_deg: 10.0  # ≤ this rotation per frame
  long_path_positions: 36  # longer paths turn to travel, follow, turn to goal
  turn_steps: 18  # frames of each of those turns
eval:
  gt_points: 200000  # GT points sampled evenly over the mesh area
  gt_seed: 0  # seed of the GT sampling and nothing else (same GT for every run)
  completion_threshold_m: 0.05  # Completion Ratio threshold
  thin_voxel_m: 0.01  # reconstruction points: Gaussian centres, one per voxel of this
  observable_voxel_m: 0.1  # voxel of the GT free-space flood fill
  observable_range_m: 10.0  # a viewpoint sees at most this far
  viewpoint_spacing_m: 0.3  # lattice of the dense viewpoint set
  viewpoint_tests: 256  # nearest lattice viewpoints tried per GT point
  render_views: 10  # held-out views for PSNR / SSIM / depth L1
  render_seed: 0  # seed of the held-out views (same for every run)
detection_every: 10  # K (eq. 3): detect at a planning step when this many frames arrived since the last detection
detect_along_path: false  # also detect every K frames along a path (the paper detects at planning steps only)
detector:
  type: "oracle"  # oracle = boxes from the simulator's instance image, optional noise | yolox = YOLOX-Nano through OpenCV DNN, COCO classes | external = JSON lines over a subprocess, detector.command
  noise: "none"  # oracle noise: none | realistic (preset) | custom (the fields below)
  model: ""  # yolox: path of the ONNX model (required for it; e.g. ../shared/models/yolox_nano.onnx)
  command: ""  # external: command started with /bin/sh -c, JSON lines on stdin/stdout
  timeout_s: 10.0  # external: a reply slower than this is logged and counts as no detections
  queries: []  # vocabulary Q: query words (empty: every non-structural class the detector knows)
  miss_probability: 0.0  # custom noise: a true box is missed with this probability
  box_jitter: 0.0  # custom noise: box edges move by N(0, this · box size)
  score_noise: 0.0  # custom noise: score += N(0, this)
  label_confusion: 0.0  # custom noise: the label becomes another object class with this probability
  false_positives: 0.0  # custom noise: mean spurious boxes per frame
  min_area_px: 100  # oracle: an instance needs this many visible pixels
  area_scale_px: 1020.0  # oracle score = (1 − exp(−area / this)) · (1 − truncation_penalty · border sides / 4)
  truncation_penalty: 0.5  # oracle: score loss of a box touching all four image borders
  score_threshold: 0.25  # η_det (eq. 3): detections below this are dropped
dump_planning_dir: ""  # non-empty: write everything each selection used, one JSON per planning step (README: schema)
occamview:
  proxy_variant: "detected"  # proxy localisation: detected = the object memory as detected (the method) | random-center = each box moved to a random observed OCC voxel | gt-box = the ground-truth boxes of the detected instances
  lambda: 0.5  # λ (eq. 10): weight of the normalised proxy coverage
  tau: 0.85  # τ (eq. 12): geo-floor, share of the best normalised IG_geo
  tau_conf: 0.5  # τ_conf (eq. 9): objects with a lower weight are not used
  normalisation: max  # normalisation of IG_geo and AC over the candidates: max (x / max) | minmax
  near_m: 0.2  # frustum near plane of eq. 9
  far_m: 10.0  # frustum far plane of eq. 9
  occlusion: true  # false: vis ≡ 1 (ablation no-occlusion)
  outward: true  # false: outward test ≡ 1 (ablation no-outward)
  prune: true  # true: exact AC only where the choice needs it (same choice, reason and ACs as false, which scores every candidate)
  proxy:
    padding_m: 0.3  # h_j = clamp(r_j / 2 + padding, h_min, h_max)
    h_min_m: 0.2  # lower bound of the proxy half-extent
    h_max_m: 1.5  # upper bound of the proxy half-extent
memory:
  min_valid_pixels: 20  # a detection needs this many valid depth pixels in its box
  center_fraction: 0.3333333333333333  # the object depth d_c = median depth of this central share of the box
  depth_band_min_m: 0.15  # kept: |depth − d_c| ≤ half the box's metric size, at least this
  depth_band_max_m: 1.0  # … and at most this
  merge_distance_m: 0.5  # δ_merge: same label and centroids closer than this merge
