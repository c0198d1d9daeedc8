# Proxy localisation at f160 on the homes set: Object Completion and scene C.R.
name: ablation-proxy-homes
scenes:
  - {name: studio, home: Studio}
  - {name: round, home: 1BedroomApartmentWithRoundWall}
  - {name: 2br, home: 2BedroomApartment}
  - {name: bow, home: 2BedroomApartmentWithBowWindow}
  - {name: 3br, home: 3BedroomApartment}
budgets: [160]
seeds: [0, 500, 1000, 1500, 1999]
config:
  grid: {surface_dist_m: 0.3}
methods:
  - name: geometric
    config: {method: geometric}
  - name: random-center
    config: {method: occamview, detector: {noise: realistic}, occamview: {proxy_variant: random-center}}
  - name: detected
    config: {method: occamview, detector: {noise: realistic}}
  - name: gt-box
    config: {method: occamview, detector: {noise: realistic}, occamview: {proxy_variant: gt-box}}
