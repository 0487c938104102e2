view:
  ros__parameters:
    host: '127.0.0.1'
    port: 8765
    image_rate: 30.0
    scalar_rate: 100.0
    topics: ['/ssm/vehicle/odom', '/ssm/vehicle/tyre_state', '/ssm/camera/image_raw', '/ssm/camera/camera_info', '/ssm/controller/log', '/ssm/controller/state', '/ssm/mocap/markers', '/ssm/vehicle/status']
