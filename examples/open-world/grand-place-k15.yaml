# Grand'Place (OSM, level 1): the venue map shows 15 of its 97 shops (simulated).
base: ../explore-scene2.yaml
environment:
  params:
    world: {source: osm, osm_path: examples/venues/grand-place.geojson, osm_level: 1, seed: 0, pedestrians: 16}
    venue_map: {source: generated, warp: 0.06, rotation_deg: 20, landmark_count: 15}
run:
  max_sim_time_s: 1800
