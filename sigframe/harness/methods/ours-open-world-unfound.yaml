description: "ours-open-world-confirm whose sign candidates carry, for their viewpoints, their best match among the landmarks not found yet when none of Eq. 1's candidates passes (run viewpoint_scores all_landmarks): at procedural-a from start 0, seed 0, -disagree read the true sign of 鳳仔 weakly (0.305 against all names) from 155 s, retired 鳳仔 at 167 s, and drove to that sign's viewpoint only at 962 s, when one frontier was left: 鳳仔 was not among Eq. 1's candidates of the landmarks found after it, so the viewpoint carried the sign's match among those (python benchmarks/goal_probe.py examples/open-world/procedural-a.yaml --name 鳳仔 --method ours-open-world-disagree --seed 0 --start 0 --to 970)"
paper: beyond the paper (ours-open-world-confirm whose viewpoints look again at weak readings of any landmark not found)
extends: ours-open-world-confirm
set:
  - "run.viewpoint_scores=all_landmarks"
