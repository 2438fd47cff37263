# Beyond the paper: the recognition of ours-open-world-disagree: open-world-bend.yaml whose calibration also
# weighs how confidently the reading closest to a name says another (recognizer reading_disagreement).
spotter:
  name: ppocr
  params: {det_score_mode: slow, det_precision: int8, zoom_regions: 3, arc_regions: 3}
generator: {name: synth}
recognizer:
  name: retrieval
  params:
    evidence: visual+chars
    string_weight: 0.3
    calibrated: true
    gamma_recall: 0.5
    surplus_max: 0.2
    reading_disagreement: true
