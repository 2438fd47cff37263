description: "ours-open-world with Eq. 1's h-hop restriction held strictly: a name outside the neighbours accepted only at 0.9, as in ours-open-set"
paper: beyond the paper (the ablation of ours-open-world's acceptance outside the h-hop neighbours)
extends: ours-open-world
set:
  - "run.unrestricted_accept=0.9"
