# Beyond the paper: the recognition of ours-open-world-disagree: open-world-bend.yaml whose calibration also
# weighs how confidently the reading closest to a name says another (recognizer reading_disagreement).
base: open-world-bend.yaml
recognizer:
  params: {reading_disagreement: true}
