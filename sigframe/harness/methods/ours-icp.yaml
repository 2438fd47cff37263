description: "Ours with ICP refinement of the venue-map alignment against every observed text instance"
paper: Section IV-C (ICP), measured off by default
set: [aligner.params.icp=true]
