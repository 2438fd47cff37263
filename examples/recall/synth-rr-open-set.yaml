# Beyond the paper: open-set recognition. The score is a calibrated probability that the sign shows the
# name (visual + chars score, its margin over every other name, the reading's edit similarity), fitted on
# the generator's renders of background names (plugins/recognizers/open_set.py); accepted at 0.5.
spotter: {name: ppocr}
generator: {name: synth}
recognizer:
  name: retrieval
  params: {evidence: visual+chars, string_weight: 0.3, calibrated: true, gamma_recall: 0.5}
