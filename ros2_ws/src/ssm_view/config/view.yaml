view:
  ros__parameters:
    host: '127.0.0.1'
    port: 8765
    image_rate: 30.0
    scalar_rate: 100.0
