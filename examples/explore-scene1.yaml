# Signage-aware exploration of the paper's scenario 1 (4 landmarks), simulated.
# The method is explore-scene2.yaml's; only the venue (and its time limit) differ.
# Baseline: --set planner.name=rrt-exploration ; ablation: --set planner.params.beta=3
base: explore-scene2.yaml
environment:
  params:
    world: {source: scene1, seed: 0, pedestrians: 4}
run:
  max_sim_time_s: 400
