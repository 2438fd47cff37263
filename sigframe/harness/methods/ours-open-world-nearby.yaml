description: "ours-open-world-confirm whose sign candidates carry, for their viewpoints, their best match among the landmarks not found yet that the aligned venue map puts within two standard deviations of the sign (at least 5 m each) when none of Eq. 1's candidates passes (run viewpoint_scores placed_near): -unfound, which takes that match among all the landmarks not found, found 鳳仔 at procedural-a from start 0 at 373-390 s against -confirm's 180, 678 and 696 s, but at procedural-b from start 1, seed 1 drove to 37 sign viewpoints against 9 and found the last landmark at 960 s against 662 s: the best of many names' weak matches is no probability of any one of them"
paper: beyond the paper (ours-open-world-unfound whose weak readings count only where the venue map puts the landmark)
extends: ours-open-world-confirm
set:
  - "run.viewpoint_scores=placed_near"
