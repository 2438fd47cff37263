description: "ours-open-world-onward whose landmarks retired by their seen place come back once the route has nothing else left, with the walls round their place looked at twice as far each time (run.retired_widen 2: 5, 10, then 20 m): at the scene2 mall 楠天's sign, on a corridor wall 12 m from its predicted place, was passed edge-on and never read once 楠天 was retired"
paper: beyond the paper (ours-open-world-onward with a retired landmark's search widened at the end of the route)
extends: ours-open-world-onward
set:
  - "run.retired_widen=2"
