# Caserne de Bonne (OSM, level 0): the venue map shows 11 of its 33 shops (simulated).
base: ../explore-scene2.yaml
environment:
  params:
    world: {source: osm, osm_path: examples/venues/caserne.geojson, osm_level: 0, seed: 0, pedestrians: 12}
    venue_map: {source: generated, warp: 0.06, rotation_deg: 20, landmark_count: 11}
run:
  max_sim_time_s: 1200
