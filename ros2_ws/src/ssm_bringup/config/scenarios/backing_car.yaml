# Backing car (issue 15, docs/PHYSICS.md 12.4): a front-steer car of the paper's size driving backwards, described in its travel frame (leading axle = geometric rear); about 1.0 m/s (duty 0.45).
# The paper: "backward movement of a front wheel steering vehicle is equivalent to a rear wheel
# steering vehicle". Driving backwards, the geometric rear axle (unsteered) leads and the
# steered geometric front axle trails; the SSM arm pivots at the leading axle and points the
# way the car goes (backwards), the camera looks behind the car. The plant is written in the
# travel frame (the body frame turned by 180 deg: a rotation, so CCW angles keep their sign):
# its "front" is the geometric rear axle, 0.15 m behind the CG with 4.49 N and the rear tyre
# curve (eq. 9), its "rear" is the steered geometric front axle, 0.075 m ahead of the CG with
# 9.02 N and the front tyre curve (eq. 8); the law is the paper's, steering the trailing
# axle at -2 x the arm angle. Not equivalent: the plant drives its trailing (steered) axle,
# the real car its leading one, and the paper model's drift cases act on the trailing axle
# (none occur at this speed); see section 12.4.
/**:
  ros__parameters:
    vehicle:
      l_f: 0.15           # CG to the leading axle (the geometric rear axle) [m]
      l_r: 0.075          # CG to the trailing, steered axle (the geometric front axle) [m]
controller:
  ros__parameters:
    front_ratio: 0.0      # the leading axle is not steered
    rear_ratio: -2.0      # eq. 1 on the trailing axle (the car's front wheels)
vehicle_sim:
  ros__parameters:
    vehicle:
      front_load: 4.49    # W of the leading axle (Table 1: W_r of the geometric rear) [N]
      rear_load: 9.02     # W of the trailing axle (Table 1: W_f of the geometric front) [N]
    tyre:
      front_coefficients: [-2.542e-5, 2.183e-3, -7.066e-2, 1.118, 5.146e-2]   # eq. 9 (rear tyres)
      rear_coefficients: [-2.146e-5, 1.824e-3, -5.923e-2, 0.958, 8.391e-2]    # eq. 8 (front tyres)
      front_measuring_load: 4.12
      rear_measuring_load: 3.63
    initial:
      x: -0.5
      y: -0.5
      theta: 0.0
      speed: 1.0
    sim:
      laps: 2             # end of the run (./scripts/run --duration/--laps override)
    motor:
      drive_duty: 0.45
    friction:
      model: 'variable'
