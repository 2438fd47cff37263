description: "Classic nearest-frontier exploration (Yamauchi 1997); same signage understanding"
paper: beyond the paper (a second exploration baseline)
set: ["planner={name: nearest-frontier}"]
