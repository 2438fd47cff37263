description: "ours-open-world-confirm whose next landmark g, the one Eq. 3 steers to, is one of Eq. 1's candidates at a sign within two of its standard deviations of where the aligned venue map puts it (run subgoal_candidate_sigmas 2): the route goes on to landmarks that are no h-hop neighbour of tau_{t-1} (one passed over, a replanned route), and a loosely aligned map puts g farther from its sign than candidate_radius_m (15 m), so its sign could be taken only at unrestricted_accept (0.7) while the robot looked for it; at Grand'Place k9 from start 1, seed 0, g was the library after Krys (no neighbour of Krys, placed 34 m from its sign, std 18 m), then Go Sport (placed 21 m from it), and that trial found 4 of 9"
paper: beyond the paper (ours-open-world-confirm with g a candidate of Eq. 1 round its place)
extends: ours-open-world-confirm
set:
  - "run.subgoal_candidate_sigmas=2"
