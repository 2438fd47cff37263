description: "ours-open-world-bend whose calibrated recognition score also falls as the reading closest to a name more confidently says another (recognizer reading_disagreement: a fourth feature of the calibration, the reading's confidence times one less its edit similarity, weighed -6.5 by the fit on generated renders): at procedural-a from start 0, -bend took the off-map shop 居仔, read '居仔' at confidence 1.0 five times, for the landmark 鳳仔 at 0.523 and 0.529, and stopped all_landmarks without the true one; on the recall bench (sigframe bench recall, -bend's spotter) false accepts fell from 6.7% to 2.2% of off-map views and recall@1 from 76.7% to 72.2%"
paper: beyond the paper (ours-open-world-bend with a calibration that weighs a confident reading of another name against a match)
extends: ours-open-world-bend
set:
  - "recognizer.params.reading_disagreement=true"
