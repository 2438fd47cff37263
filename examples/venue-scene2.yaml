# Venue map of the paper's scenario 2 (9 landmarks) and its TSP landmark route.
venue:
  name: image
  params:
    path: examples/venues/scene2.png
route:
  name: tsp
  params:
    gamma_map: 150   # Table I, venue-map pixels
run:
  seed: 0
  max_sim_time_s: 600
