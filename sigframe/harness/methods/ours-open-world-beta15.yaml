description: "ours-open-world with beta = 15 (Table IV's ablation in the open world)"
paper: Table IV, beta = 15, with this project's open-world changes
extends: ours-open-world
set: [planner.params.beta=15]
