description: "ours-open-world with beta = 3 (Table IV's ablation in the open world)"
paper: Table IV, beta = 3, with this project's open-world changes
extends: ours-open-world
set: [planner.params.beta=3]
