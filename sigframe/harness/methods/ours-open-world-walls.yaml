description: "ours-open-world-judge3 on a map whose walls stay walls: near the obstacle a LiDAR ray stops at, the ray clears no cell already mapped occupied (mapper keep_walls_share 0.15), so rays grazing a wall along a corridor do not carve it away into a frontier the robot keeps coming back to"
paper: beyond the paper (ours-open-world-judge3 with grazing rays kept from clearing walls)
extends: ours-open-world-judge3
set:
  - "mapper.params.keep_walls_share=0.15"
