# Defaults of the recorder node (ssm_recorder.core.params.RecorderParams); a test keeps them equal.
recorder:
  ros__parameters:
    output_dir: bag
    topics:
      - /clock
      - /ssm/vehicle/odom
      - /ssm/vehicle/joint_states
      - /ssm/vehicle/tyre_state
      - /ssm/camera/image_raw
      - /ssm/camera/camera_info
      - /ssm/controller/command
      - /ssm/controller/log
      - /ssm/controller/state
      - /ssm/mocap/markers
    progress_topic: /ssm/recorder/progress
    progress_period_steps: 10
    max_chunk_bytes: 1048576
    max_chunk_age: 0.5
    compression: zstd
    drain_timeout: 2.0
    wait_for_publishers: true
    executor: batch
    native: true
    custom_data: ''
