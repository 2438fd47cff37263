description: "ours-open-world-sought with beta = 3 (Table IV's ablation on the line's method)"
paper: Table IV, beta = 3, on ours-open-world-sought
extends: ours-open-world-sought
set: [planner.params.beta=3]
