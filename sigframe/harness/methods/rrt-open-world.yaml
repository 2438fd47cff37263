description: "The baseline planner with ours-open-world's signage understanding (calibrated open-set recognition with the zoomed pass, 0.7 outside the h-hop neighbours, the Kalman alignment): what the planner alone buys"
paper: beyond the paper (the ablation that separates ours-open-world's planner from its recognition)
set:
  - "planner.name=rrt-exploration"
  - "spotter.params.zoom_regions=3"
  - "recognizer.params.string_weight=0.3"
  - "recognizer.params.calibrated=true"
  - "recognizer.params.gamma_recall=0.5"
  - "run.viewpoint_min_score=0.2"
  - "run.unrestricted_accept=0.7"
  - "aligner={name: kalman}"
