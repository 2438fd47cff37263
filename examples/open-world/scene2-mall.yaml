# The paper's scenario 2 as a mall: its 9 landmarks among 43 shops off the map (simulated).
base: ../explore-scene2.yaml
environment:
  params:
    world: {source: scene2, layout: mall, seed: 0, pedestrians: 10}
    venue_map: {source: paper}
run:
  max_sim_time_s: 900
