# The geo-floor threshold tau at f160 on the homes set.
name: ablation-tau-homes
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
  - name: tau0.0
    config: {method: occamview, detector: {noise: realistic}, occamview: {tau: 0.0}}
  - name: tau0.70
    config: {method: occamview, detector: {noise: realistic}, occamview: {tau: 0.70}}
  - name: tau0.85
    config: {method: occamview, detector: {noise: realistic}, occamview: {tau: 0.85}}
  - name: tau0.95
    config: {method: occamview, detector: {noise: realistic}, occamview: {tau: 0.95}}
