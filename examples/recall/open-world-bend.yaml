# Beyond the paper: the recognition of the episode preset ours-open-world-bend (and the presets it extends
# from -surplus on), for the open-set bench: int8 detector with the zoomed and arched-text passes, the
# calibrated open-set score accepted at 0.5, and a name refused when its sign reads it with more text.
spotter:
  name: ppocr
  params: {det_score_mode: slow, det_precision: int8, zoom_regions: 3, arc_regions: 3}
generator: {name: synth}
recognizer:
  name: retrieval
  params: {evidence: visual+chars, string_weight: 0.3, calibrated: true, gamma_recall: 0.5, surplus_max: 0.2}
