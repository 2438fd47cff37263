# Signage-aware exploration of the paper's scenario 2 (9 landmarks), simulated.
# Baseline: --set planner.name=rrt-exploration ; ablation: --set planner.params.beta=3
environment:
  name: sim-mall
  params:
    # landmarks-only: the worlds the README's Table III-IV were measured in (the open-world suite uses the mall layout)
    world: {source: scene2, layout: landmarks-only, seed: 0, pedestrians: 8}
    venue_map: {source: paper}
mapper: {name: occupancy}
frontier_detector: {name: grid}
spotter:
  name: ppocr
  # int8 detector: about 3x faster on a CPU, the same recognitions on simulated
  # frames (README, "Speed"); calibrated on synthetic text images
  params: {det_precision: int8}
generator: {name: synth}
recognizer:
  name: retrieval
  params:
    evidence: visual+chars
    h: 1
    # the paper's 0.3 is for ESTextSpotter features; for PP-OCRv6 features the
    # simulated recall bench puts wrong matches below 0.65 (README, Table II)
    gamma_recall: 0.65
fusion: {name: ovir3d, params: {gamma_s: 0.5, gamma_d: 3.0}}
route: {name: tsp, params: {gamma_map: 150}}
aligner: {name: magsac}
planner:
  name: signage-aware
  params: {eta: 0.1, lambda: 5, mu_gain: 5, mu_radius: 10, beta: 9}
path_planner: {name: astar}
run:
  seed: 0
  max_sim_time_s: 600
  step_s: 1.0
  replan_s: 2.0
