# The node graph of ssm-sim, read by both ./scripts/run (ssm_bringup.launcher) and
# launch/ssm.launch.py through ssm_bringup.graph, so the two cannot drift apart.
#
#   name        node name (also the section name in parameter files)
#   package     ROS package of the executable
#   executable  console script (ros2 run <package> <executable>)
#   params      parameter files with the node's defaults, relative to the package's share dir
#   params_class  module:Class of the node's parameter dataclass (validation before start)
#   follower    progress topic: the plant never runs more than a window ahead of this node
#   optional    started only when the run asks for it (record: recorder)
nodes:
  - name: vehicle_sim
    package: ssm_vehicle_sim
    executable: vehicle_sim
    params: [config/vehicle_sim.yaml]
    params_class: ssm_vehicle_sim.core.params:VehicleSimParams
  - name: camera
    package: ssm_camera
    executable: camera
    params: [config/camera.yaml]
    params_class: ssm_camera.core.params:CameraParams
  - name: controller
    package: ssm_controller
    executable: controller
    params: [config/controller.yaml]
    params_class: ssm_controller.core.params:ControllerParams
  - name: mocap
    package: ssm_mocap
    executable: mocap
    params: [config/mocap.yaml]
    params_class: ssm_mocap.core.params:MocapParams
    follower: /ssm/mocap/progress
  - name: recorder
    package: ssm_recorder
    executable: recorder
    params: [config/recorder.yaml]
    params_class: ssm_recorder.core.params:RecorderParams
    follower: /ssm/recorder/progress
    optional: record
