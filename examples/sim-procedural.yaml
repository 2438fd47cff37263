# A seeded procedural mall (16 shops) for tests and scale runs.
environment:
  name: sim-mall
  params:
    world: {source: procedural, shops: 16, seed: 0}
    venue_map: {source: generated}
run:
  seed: 0
  max_sim_time_s: 900
