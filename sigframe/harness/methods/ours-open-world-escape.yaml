description: "ours-open-world-arcs whose robot, bumped six steps in a row whatever the goal (wedged), backs off along the map's most open line out, turning first (control.backoff_after_bumps 6, backoff_heading open): at Grand'Place the path follower pressed it into notches and pockets where straight back was blocked too, and it never moved again"
paper: beyond the paper (ours-open-world-arcs with a wedged robot's back-off along the most open way)
extends: ours-open-world-arcs
set:
  - "control.backoff_after_bumps=6"
  - "control.backoff_heading=open"
