# The paper's scenario 2 (9 landmarks), simulated; the robot is given the real venue map.
environment:
  name: sim-mall
  params:
    world: {source: scene2, seed: 0, pedestrians: 8}
    venue_map: {source: paper}
venue:
  name: json
  params: {path: plugins/environments/sim_mall/data/scene2.venue.json}
route:
  name: tsp
  params: {gamma_map: 150}
run:
  seed: 0
  max_sim_time_s: 600
