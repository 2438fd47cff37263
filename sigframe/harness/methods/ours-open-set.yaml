description: "Ours with open-set recognition: a calibrated probability that the sign shows the name (score, margin over every other name, the reading's edit similarity), accepted at 0.5"
paper: beyond the paper (its recognizer assumes every sign seen is on the map)
set:
  - "recognizer.params.string_weight=0.3"
  - "recognizer.params.calibrated=true"
  - "recognizer.params.gamma_recall=0.5"
  - "run.viewpoint_min_score=0.2"
  - "run.unrestricted_accept=0.9"
