# Signage-aware exploration of an OpenStreetMap mall (Grand'Place, Grenoble, level 1; 97 shop rooms),
# simulated. The method is explore-scene2.yaml's; only the venue differs: the world comes from the
# OSM file and the robot gets a generated, distorted venue map of it.
base: explore-scene2.yaml
environment:
  params:
    world: {source: osm, osm_path: examples/venues/grand-place.geojson, osm_level: 1, seed: 0, pedestrians: 16}
    venue_map: {source: generated, warp: 0.06, rotation_deg: 20}
run:
  max_sim_time_s: 3600
