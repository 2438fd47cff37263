description: "ours-open-world with beta = 15 (Table IV's ablation in the open world)"
paper: Table IV, beta = 15, with this project's open-world changes
set:
  - "spotter.params.zoom_regions=3"
  - "recognizer.params.string_weight=0.3"
  - "recognizer.params.calibrated=true"
  - "recognizer.params.gamma_recall=0.5"
  - "run.viewpoint_min_score=0.2"
  - "run.unrestricted_accept=0.9"
  - "aligner={name: kalman}"
  - "planner.params.viewpoint_hysteresis=true"
  - "planner.params.beta=15"
