description: "The paper's method: signage-aware planner (Eqs. 3-5, Table I, beta 9) with the configs' recognizer"
paper: Table III, "Ours"
set: []
