# Defaults of the vehicle_sim node: exactly the defaults of
# ssm_vehicle_sim.core.params.VehicleSimParams (a unit test compares them).
# Nested maps give dotted names: tyre: {beta_fit_max: 30.0} is tyre.beta_fit_max.
vehicle_sim:
  ros__parameters:
    vehicle:
      mass: 1.378   # vehicle mass m [kg]
      yaw_inertia: 0.0058   # moment of inertia I about the vertical axis through the CG [kg m^2]
      l_f: 0.075   # distance from the CG to the front axle P [m]
      l_r: 0.15   # distance from the CG to the rear axle Q [m]
      front_load: 9.02   # contact force W_f of the front axle (both tyres) [N]
      rear_load: 4.49   # contact force W_r of the rear axle (both tyres) [N]
      cg_height: 0.05   # height H of the CG (Table 1; load transfer of tyre.model physical, unused by the paper model) [m]
      tread: 0.134   # tread width b (Table 1; lateral load transfer of tyre.model physical, unused by the paper model) [m]
      tyre_radius: 0.0295   # tyre radius r_tire [m]
      rolling_resistance: 0.0   # rolling resistance coefficient of every tyre (force = coefficient x axle load against the rolling direction); the paper has none while the tyres grip
    tyre:
      model: 'paper'   # paper: eqs. (8)/(9) as applied by eqs. (13)/(14) with the friction cases of Table 3 (friction.*); physical: the curves scaled by the actual normal load, friction circle per axle, load transfer, tyre relaxation
      front_coefficients: [-2.146e-05, 0.001824, -0.05923, 0.958, 0.08391]   # eq. (8) U_1(beta), used by the front tyres: coefficients of beta^4 .. beta^0 [N]
      rear_coefficients: [-2.542e-05, 0.002183, -0.07066, 1.118, 0.05146]   # eq. (9) U_2(beta), used by the rear tyres: coefficients of beta^4 .. beta^0 [N]
      beta_fit_max: 30.0   # largest slip angle of the fitted range; the force is held at its value there for larger slip angles [deg]
      tyres_per_axle: 2   # tyres on each axle (eqs. 13/14 apply twice the tyre force)
      slip_speed_epsilon: 0.05   # floor of |longitudinal axle speed| in the slip angle atan2(v_lat, max(|v_long|, epsilon)); keeps a stopped car regular [m/s]
      front_measuring_load: 3.63   # tyre.model physical: contact force of one tyre at which the front curve (eq. 8) was measured [N]
      rear_measuring_load: 4.12   # tyre.model physical: contact force of one tyre at which the rear curve (eq. 9) was measured [N]
      relaxation_length: 0.03   # tyre.model physical: relaxation length sigma; the lateral force follows its steady value with time constant sigma / |v_long| (about the tyre radius) [m]
      rear_ackermann: false   # tyre.model physical: steer each rear wheel to its own Ackermann angle tan(d_i) = tan(d_r) / (1 + y_i tan(d_r) / L), y_i = +-tread/2, with its own slip angle, load and friction circle; false: both wheels at the bicycle angle d_r
    friction:
      model: 'variable'   # variable: cases 1-2-3 of Table 3; static: case 1 forever
      case1_mu_s: 0.9   # case 1 (grip): front cornering compensation mu_s
      case1_mu_f: 1.0   # case 1 (grip): rear cornering compensation mu_f
      case1_mu_k: 0.0   # case 1 (grip): rear kinetic friction coefficient mu_k
      case2_mu_s: 0.72   # case 2 (drift): front cornering compensation mu_s
      case2_mu_f: 0.01   # case 2 (drift): rear cornering compensation mu_f
      case2_mu_k: 0.01   # case 2 (drift): rear kinetic friction coefficient mu_k
      case3_mu_s: 0.72   # case 3 (slip): front cornering compensation mu_s
      case3_mu_f: 0.54   # case 3 (slip): rear cornering compensation mu_f
      case3_mu_k: 0.81   # case 3 (slip): rear kinetic friction coefficient mu_k
      drift_duration: 0.018   # T_d: how long case 2 lasts before case 3 begins [s]
      drift_trigger_mu: 0.9   # case 1 -> 2 when the rear cornering force of the grip model exceeds drift_trigger_mu x W_r (the rear Coulomb limit)
      end_of_slip_angle: 0.1   # case 3 ends (back to grip) when |rear slip angle| is below this and the grip demand within the drift trigger [rad]
      speed_epsilon: 0.01   # regularisation speed of the kinetic friction direction v_Q / sqrt(|v_Q|^2 + epsilon^2) [m/s]
    motor:
      no_load_speed: 3255.0   # N_f: motor no-load speed at full duty (gives 2.2 m/s) [rpm]
      stall_torque: 0.025   # T_m: motor stall torque at full duty [N m]
      gear_ratio: 4.57   # n_d: reduction from motor to rear wheels
      drive_duty: 1.0   # PWM duty of the drive at command 1 (the run's speed setting)
      brake_mu: 0.5   # brake at drive command 0: Coulomb force brake_mu x W_r against the rear axle's rolling direction
      brake_speed_epsilon: 0.02   # regularisation speed of the brake force direction [m/s]
    arm_servo:
      time_constant: 0.005   # first-order lag of the arm angle (0: none) [s]
      rate_limit: 20.0   # largest arm angular speed [rad/s]
      max_angle: 1.2   # mechanical limit of |arm angle| [rad]
      encoder_counts: 4096   # rotary encoder counts per arm revolution (measured angle is quantised to 2 pi / counts)
    steer_servo:
      dead_time: 0.004   # delay before a steering target reaches the servo (rounded to ns) [s]
      time_constant: 0.02   # first-order lag of the steering angle (0: none) [s]
      rate_limit: 10.0   # largest steering angular speed [rad/s]
      max_angle: 0.6   # limit of |rear steering angle| [rad]
      sensor_resolution: 0.0   # quantisation of the measured steering angle (0: the true angle is reported) [rad]
    front_steer_servo:
      dead_time: 0.004   # delay before a front steering target reaches the servo (rounded to ns) [s]
      time_constant: 0.02   # first-order lag of the front steering angle (0: none) [s]
      rate_limit: 10.0   # largest front steering angular speed [rad/s]
      max_angle: 0.6   # limit of |front steering angle| [rad]
      sensor_resolution: 0.0   # quantisation of the measured front steering angle (0: the true angle is reported) [rad]
    sim:
      clock_mode: 'lockstep'   # lockstep: a step waits for its command and the followers; realtime: paced by the wall clock
      physics_step: 0.0001   # RK4 substep; must divide 1 ms exactly [s]
      control_latency_steps: 1   # d: a command answering frame j acts from step j + d
      lockstep_timeout: 10.0   # longest wall-clock wait for a command or a follower [s]
      follower_window_steps: 25   # how many steps followers may lag behind the plant (a short window keeps queues short: measured faster than 200)
      duration: 0.0   # simulated time of a run (0: until stopped) [s]
      laps: 0   # end the run once the front axle has completed this many laps (0: no lap limit)
      realtime_factor: 1.0   # realtime mode: simulated seconds per wall second
      max_speed: 20.0   # the run fails as diverged above this CG speed [m/s]
    ros:
      wait_for_nodes: ['camera', 'controller', 'mocap']   # nodes that must be present before sim time starts
      start_timeout: 60.0   # longest wall-clock wait for wait_for_nodes; then the node fails naming the nodes it has not seen [s]
      followers: ['/ssm/mocap/progress']   # progress topics of followers the plant may not outrun
      executor: 'events'   # rclpy executor of the node
    initial:
      x: -0.5   # CG x in the course frame [m]
      y: -0.5   # CG y in the course frame [m]
      theta: 0.0   # heading (CCW from +x) [rad]
      speed: 2.0   # CG velocity along the body axis a1 [m/s]
      lateral_speed: 0.0   # CG velocity along the body axis a2 (left) [m/s]
      yaw_rate: 0.0   # yaw rate (CCW positive) [rad/s]
      arm_angle: 0.0   # camera arm angle, also its target until the first command [rad]
      steer_angle: 0.0   # rear steering angle, also its target until the first command [rad]
      drive: 1.0   # drive command until the first command
    course:
      file: ''   # course file: a bundled name (oval, s_bend, tight_curve, bay, ellipse) or a path; empty: the oval below
      straight_length: 0.7   # length of each straight [m]
      radius: 0.5   # radius of the semicircles' centreline [m]
      start_x: -0.5   # x of the start point A (left end of the bottom straight) [m]
      start_y: -0.5   # y of the start point A [m]
      tape_width: 0.02   # width of the white tape [m]
      tape_gaps: []   # covered stretches of tape as progress pairs [s0_start, s0_end, s1_start, s1_end, ...] [m]. (dynamic on the camera)
