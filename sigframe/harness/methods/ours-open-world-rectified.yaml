description: "ours-open-world-calibrated that also reads the walls the camera sees askew: each frame's vertical walls seen 45 deg or more off their normal (two at most) are fitted to its depth and warped to a head-on view, and the spotter reads those views too (run.wall_views, sigframe/rectify.py). A forward camera of 70 deg passes a corridor's signs 55 deg or more off their normal: at Grand'Place from start 1 the robot drove 3 m from Krys, Shampoo and Celio Club and read none of them"
paper: beyond the paper (ours-open-world-calibrated with signs read on facade-rectified views)
extends: ours-open-world-calibrated
set:
  - "run.wall_views.max_walls=2"
