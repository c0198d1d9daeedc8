# Whole multi-storey houses, now that staircase openings join their levels: where the agent goes,
# how planning spends the frames, how often OccamView's proxies are in view. Not an evaluation
# protocol (no method choice is made on it); the report's behaviour table reads it.
name: analysis-houses
scenes:
  - {name: attic_house, home: 3BedroomHouseWithAttic}
  - {name: basement_house, home: 2BedroomHouseWithBasement}
  - {name: mezzanine_house, home: 3BedroomHouseWithMezzanine}
budgets: [80, 200]
seeds: [0, 500]
config:
  grid: {surface_dist_m: 0.3}
methods:
  - name: geometric
    config: {method: geometric}
  - name: occamview
    config: {method: occamview, detector: {type: oracle, noise: realistic}}
