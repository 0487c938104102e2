# Defaults of the camera node: exactly the defaults of ssm_camera.core.params.CameraParams
# (tests/unit/camera/test_camera_params.py compares them). Optics chosen in
# docs/CAMERA_AND_CONTROL.md. Nested maps give dotted names (course.radius).
camera:
  ros__parameters:
    camera_height: 0.12     # optical centre above the floor [m] (shared with the controller)
    look_ahead: 0.225       # optical axis meets the floor this far along the arm (L) [m]; tilt = atan(h/L) = 28.07 deg
    focal_px: 150.0         # focal length [px] (8.7 mm at 57.8 um pixel pitch); tape 11.8 px wide on the centre row
    image_size: 128         # sensor width = height [px], fixed
    background_level: 20    # black floor [DN]
    tape_level: 230         # white tape [DN]
    gain: 1.0               # sensor gain (1 = off)
    noise_sigma: 0.0        # Gaussian sensor noise [DN] (0 = off)
    blur_sigma: 0.0         # Gaussian optical blur [px] (0 = off)
    seed: 0                 # noise seed: default_rng((seed, frame stamp ns))
    input_depth: 1000       # input history: 1000 every state (lockstep), 1 only the newest (realtime)
    frame_id: 'camera_optical'   # REP-103 optical frame of image_raw and camera_info
    vehicle:
      l_f: 0.075            # CG to the front axle, the pan axis [m] (shared)
    course:                 # the plant's course group, shared: scenarios set it once under /** for every node
      file: ''              # course file (bundled name or path); empty: the oval below
      straight_length: 0.7  # [m]
      radius: 0.5           # [m]
      start_x: -0.5         # [m]
      start_y: -0.5         # [m]
      tape_width: 0.02      # [m]
      tape_gaps: []   # covered stretches of tape [s_start, s_end, ...] of progress [m] (dynamic on the camera)
