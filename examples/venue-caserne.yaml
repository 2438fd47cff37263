# OSM indoor map of Caserne de Bonne, level 0 (33 shops), in metres.
venue:
  name: osm-indoor
  params:
    path: examples/venues/caserne.geojson
    level: 0
route:
  name: tsp
  params:
    gamma_map: 20    # metres: this venue map is metric, unlike the paper's
run:
  seed: 0
  max_sim_time_s: 1200
