# Defaults of the controller node: exactly the defaults of
# ssm_controller.core.params.ControllerParams (tests/unit/controller/test_controller_params.py
# compares them). Control law and reasons in docs/CAMERA_AND_CONTROL.md.
controller:
  ros__parameters:
    kp: 1.0                 # arm gain on the tape bearing (1: target = arm angle pointing at the tape) (dynamic)
    kd: 0.0                 # arm gain on the bearing rate [s] (dynamic)
    ki: 0.0                 # arm gain on the bearing integral [1/s] (dynamic)
    derivative_tau: 0.003   # low-pass time constant of the bearing rate [s] (dynamic)
    integral_limit: 0.1     # largest |ki * integral| [rad] (dynamic)
    arm_limit: 0.8          # largest |arm target| [rad]
    rear_ratio: -2.0        # rear steer target = ratio x measured arm angle (eq. 1) (dynamic)
    front_ratio: 0.0        # front steer target = ratio x measured arm angle (0: not steered) (dynamic)
    steer_limit: 0.6        # largest |steer target| [rad]
    front_steer_limit: 0.6  # largest |front steer target| [rad]
    lost_timeout: 0.05      # no tape for longer than this: hold arm and steering, drive 0 [s]
    resume_frames: 3        # consecutive frames with tape to resume after a stop
    log_period: 0.01        # log records every 10 ms of frame stamps [s]
    camera_height: 0.12     # camera optical centre above the floor, h [m] (robot mounting)
    look_ahead: 0.225       # optical axis meets the floor this far along the arm, L [m]
    focal_px: 150.0         # fx until CameraInfo arrives [px]
    cx: 63.5                # principal point column until CameraInfo arrives [px]
    cy: 63.5                # principal point row = reference row until CameraInfo arrives [px]
    image_width: 128        # expected frame width until CameraInfo arrives [px]
    image_height: 128       # expected frame height until CameraInfo arrives [px]
    detect:
      threshold_mode: 'otsu'  # otsu (per frame) or fixed
      fixed_threshold: 125    # threshold in fixed mode [DN]
      min_contrast: 40.0      # mean tape minus mean floor needed to see tape [DN]
      noise_margin: 3.0       # floor sigmas above the floor mean where centroid weights start
      band_half_rows: 16      # rows above/below the reference row used [px]
      fit_order: 2            # 1 line, 2 parabola through the row centroids
      min_stripe_px: 2        # fewest bright pixels of a stripe row [px]
      max_stripe_px: 48       # most bright pixels of a stripe row [px]
      min_quality: 0.3        # fraction of band rows with a stripe needed for a detection
    inputs:
      reliability: 'reliable'         # best_effort for most real camera drivers
      durability: 'transient_local'   # volatile for drivers that publish volatile
      sync: 'exact'                   # exact (lockstep sim) or latest (real robot)
      depth: 1000                     # input history: 1000 every message, 1 only the newest (realtime)
      executor: 'events'              # events or single_threaded
