# A seeded procedural mall (seed 11): 40 shops, the venue map shows 9 (simulated).
base: ../explore-scene2.yaml
environment:
  params:
    world: {source: procedural, shops: 40, seed: 11, pedestrians: 10}
    venue_map: {source: generated, warp: 0.06, rotation_deg: 20, landmark_count: 9}
run:
  max_sim_time_s: 1200
