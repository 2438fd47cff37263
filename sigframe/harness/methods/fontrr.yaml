description: "Ours with FontRR priors: the names rendered in one plain font instead of stylised priors"
paper: Table II, "FontRR", in the exploration loop
set: ["generator={name: font}"]
