# Defaults of node mocap (ProReflex emulation); equal to ssm_mocap.core.params.MocapParams
# (checked by tests/unit/mocap/test_params.py). Units: [m] unless noted.
mocap:
  ros__parameters:
    sample_rate: 240              # [Hz] sample n at n / sample_rate s of sim time
    marker_height: 0.05           # marker height above the course plane
    noise_sigma: 6.667e-05        # Gaussian measuring error per axis (0.06667 mm) ...
    noise_limit: 0.0002           # ... truncated to +-0.2 mm (3 sigma)
    seed: 0                       # numpy.random.default_rng seed (error and occlusion)
    occlusion_probability: 0.0    # [-] per sample and marker: chance that a dropout starts
    occlusion_length: 24          # [samples] length of one dropout (0.1 s at 240 Hz)
    volume_min: [-1.6, -1.1, -0.1]  # capture volume, lower corner (x, y, z) in frame mocap
    volume_max: [1.3, 1.1, 1.0]     # capture volume, upper corner
    export_path: ''               # ProReflex-like TSV written during the run ('' = none)
    executor: events              # rclpy executor: events (less CPU) or single_threaded
    vehicle:                      # markers at the axle centres (shared with the plant)
      l_f: 0.075                  # front marker ahead of the CG
      l_r: 0.15                   # rear marker behind the CG
