description: "ours-open-world-disagree whose text instances name a landmark only once seen in two frames (run recognition_min_views 2: a track confirmed before it is believed): at the scene2 mall from start 0, seed 0, -disagree took the off-map shop 潮康 for the landmark 泰潮 at 490 s (0.564) from one view of its first character alone, '潮' at 1.00, a fresh instance that the bank's readings test kept apart from the '康' beside it until its merge at 499 s, when the sign's instance, now holding '潮康', scored 泰潮 at 0.306"
paper: beyond the paper (ours-open-world-disagree with two views needed to recognise)
extends: ours-open-world-disagree
set:
  - "run.recognition_min_views=2"
