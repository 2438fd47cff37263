description: "ours-open-world-apart whose route goes on from the landmark found last, not from the found landmark read last (run.route_from last_found): at the scene2 mall from start 0, 譚仔 and Circle K, 12 m apart and both found by 92 s, were read again in turn from the junction between them, and each reading swung g between the ways the route goes on from them (楠天 to the south, CHIMAC and 泰潮 to the north) seven times from 158 to 462 s; the search found 4 of 9"
paper: beyond the paper (ours-open-world-apart with the route's progress set by new landmarks only)
extends: ours-open-world-apart
set:
  - "run.route_from=last_found"
