# Signage-aware exploration of an OpenStreetMap venue (Caserne de Bonne, Grenoble, level 0; 33 shops),
# simulated. The method is explore-scene2.yaml's; only the venue differs: the world comes from the
# OSM file and the robot gets a generated, distorted venue map of it.
base: explore-scene2.yaml
environment:
  params:
    world: {source: osm, osm_path: examples/venues/caserne.geojson, osm_level: 0, seed: 0, pedestrians: 12}
    venue_map: {source: generated, warp: 0.06, rotation_deg: 20}
run:
  max_sim_time_s: 1800
