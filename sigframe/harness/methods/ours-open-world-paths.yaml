description: "ours-open-world-arcs whose navigation cost is the way along the map as known: Eqs. 3-4's d(p, f) and the hysteresis radius are measured through the mapped walls' gaps, unknown space counted free (planner navigation_cost map), so a frontier behind a wall is not near and its hysteresis gain does not send the robot round the block; and a robot bumped six steps in a row, whatever the goal, backs straight up (control.backoff_after_bumps 6)"
paper: beyond the paper (ours-open-world-arcs with map-measured navigation costs and a wedged robot's back-off)
extends: ours-open-world-arcs
set:
  - "planner.params.navigation_cost=map"
  - "control.backoff_after_bumps=6"
