description: "Ours for the open world: open-set recognition (calibrated, zoomed second pass), the Kalman alignment that drops landmarks judged false, viewpoints with the hysteresis gain, Eq. 3 weighed by the alignment's uncertainty, the next landmark retired once its place is seen without it, weak signs looked at again before the search ends"
paper: beyond the paper (Table III's "Ours" with this project's open-world changes)
set:
  - "spotter.params.zoom_regions=3"
  - "recognizer.params.string_weight=0.3"
  - "recognizer.params.calibrated=true"
  - "recognizer.params.gamma_recall=0.5"
  - "run.viewpoint_min_score=0.2"
  - "run.unrestricted_accept=0.9"
  - "aligner={name: kalman}"
  - "planner.params.viewpoint_hysteresis=true"
  - "run.subgoal_retire_seen=0.6"
  - "planner.params.subgoal_uncertainty=true"
  - "run.revisit_min_score=0.0"
