# A recorded ROS bag played through the same agent (open loop: the robot moves as recorded).
#   sigframe run examples/replay.yaml --set environment.params.path=MY.mcap \
#       --set venue.params.path=MY-DIRECTORY.jpg --out DIR
# The perception, mapping, recognition, alignment and planning stages are explore-scene2.yaml's.
# Topic names default to the realsense2_camera and ouster-ros drivers (sigframe plugins --kind environment).
base: explore-scene2.yaml
environment:
  name: replay
  params:
    path: out/scene2/episode.mcap           # a bag: .mcap or .db3 file, rosbag2 folder, or ROS 1 .bag
    # truth: out/scene2/episode.truth.json  # optional: score the replay (the sidecar of --record)
    # labels: my-shops.csv                  # optional: name,x,y of signs in the odometry frame
venue:                                      # the venue map: a photo of the directory, a venue JSON or an OSM file
  name: image
  params: {path: examples/venues/scene2.png}
run:
  max_sim_time_s: 86400                     # the bag's end stops the episode (stop_reason: end_of_log)
