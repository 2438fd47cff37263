description: "ours-open-world-sought whose route goes on from the robot's own place (run route_from robot): the next landmark g is the first of the shortest open path from where the robot is over the landmarks left, its first leg to where the aligned venue map puts each, chosen again as landmarks are found or passed over; -sought goes on from the landmark found last, so a robot that searched far from that one for a landmark it then passed over drives back along the route. Measured (2026-12-24, simulated; Grand'Place k15, its six cells): 64 of 90 against -sought's 65 in the same environment, fewer in three cells and more in two, no gain beyond seed noise; not the line's method (docs/open-world-log.md, 'A new machine and today's packages, and the route from the robot's place')"
paper: beyond the paper (ours-open-world-sought with the route planned again from the robot's place)
extends: ours-open-world-sought
set:
  - "run.route_from=robot"
