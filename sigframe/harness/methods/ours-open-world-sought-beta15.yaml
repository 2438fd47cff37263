description: "ours-open-world-sought with beta = 15 (Table IV's ablation on the line's method)"
paper: Table IV, beta = 15, on ours-open-world-sought
extends: ours-open-world-sought
set: [planner.params.beta=15]
