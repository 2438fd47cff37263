# The paper's scenario 1 as a mall: its 4 landmarks among shops off the map (simulated).
base: ../explore-scene2.yaml
environment:
  params:
    world: {source: scene1, layout: mall, seed: 0, pedestrians: 6}
    venue_map: {source: paper}
run:
  max_sim_time_s: 600
