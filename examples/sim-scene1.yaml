# The paper's scenario 1 (4 landmarks), simulated; the robot is given the real venue map.
environment:
  name: sim-mall
  params:
    world: {source: scene1, seed: 0, pedestrians: 6}
    venue_map: {source: paper}
venue:
  name: json
  params: {path: plugins/environments/sim_mall/data/scene1.venue.json}
route:
  name: tsp
  params: {gamma_map: 150}
run:
  seed: 0
  max_sim_time_s: 400
