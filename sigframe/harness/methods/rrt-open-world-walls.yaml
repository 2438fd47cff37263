description: "rrt-open-world on the map ours-open-world-walls builds (mapper keep_walls_share 0.15): what the wall fix buys exploration alone"
paper: beyond the paper (rrt-open-world with grazing rays kept from clearing walls)
extends: rrt-open-world
set:
  - "mapper.params.keep_walls_share=0.15"
