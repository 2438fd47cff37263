description: "ours-open-world-retrace whose next landmark g is passed over once it has pulled the robot three times the drive to it without being recognised (run.subgoal_budget_factor 3, at least control.subgoal_budget_min_s): at Grand'Place k9 from start 1, seed 0, -onward's g was the library, whose sign the mall barely shows, from 414 s to 1498 s, and from start 0, seed 2, Krys from 633 s to 1570 s; neither was ever near enough for the patience or placed well enough for its seen place to retire it; measured there (4 trials, simulated): 20 of 36, as -retrace, the losses moved between trials (docs/open-world-log.md, '-budget at Grand'Place k9')"
paper: beyond the paper (ours-open-world-retrace with a time budget for the next landmark)
extends: ours-open-world-retrace
set:
  - "run.subgoal_budget_factor=3"
