# Caserne de Bonne (OpenStreetMap, level 0), simulated; the robot gets a distorted venue map.
environment:
  name: sim-mall
  params:
    world: {source: osm, osm_path: examples/venues/caserne.geojson, osm_level: 0, seed: 0, pedestrians: 12}
    venue_map: {source: generated, warp: 0.06, rotation_deg: 20}
run:
  seed: 0
  max_sim_time_s: 1200
