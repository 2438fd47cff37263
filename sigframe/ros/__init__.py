"""ROS 2 data: message conversion shared by recording (``sigframe run --record``) and replay (``environment: replay``).

``messages`` turns observations into ROS 2 messages (sensor_msgs Image,
CompressedImage, CameraInfo, PointCloud2, nav_msgs Odometry, tf2_msgs
TFMessage) and back. A live ROS 2 node would only add transport around it.
"""
