description: "ours-open-world-confirm whose next landmark g, when the alignment places it loosely, is searched for round its place once the walls where its sign is looked for are seen without it: Eq. 3 steers to the likeliest place of its sign not looked at yet, the unseen wall or frontier nearest to g within three of g's standard deviations (run subgoal_search_sigmas 3), and the time g is given counts the drive to the far edge of that search (run subgoal_budget_search_sigmas 3): at Grand'Place k15 from start 0, seed 0, -confirm's g was the library from 546 s, placed 11 m into its block and 19 m from its sign (std 13.7 m); the robot looked at the block's nearest side and the corridor beside it and passed the library over on time at 690 s, with the side its sign faces, on the concourse, never in view (python benchmarks/map_probe.py examples/open-world/grand-place-k15.yaml --name 'Bibliothèque Kateb Yacine' --method ours-open-world-confirm --at 560 620 689)"
paper: beyond the paper (ours-open-world-confirm with g searched for round its place)
extends: ours-open-world-confirm
set:
  - "run.subgoal_search_sigmas=3"
  - "run.subgoal_budget_search_sigmas=3"
