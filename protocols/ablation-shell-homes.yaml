# Both methods under each shell rule (backbone.md section 3) at f160 on the homes set.
name: ablation-shell-homes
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
  - name: geometric-activegamer
    config: {method: geometric, grid: {shell: activegamer}}
  - name: occamview-activegamer
    config: {method: occamview, grid: {shell: activegamer}, detector: {noise: realistic}}
  - name: geometric-resolve
    config: {method: geometric, grid: {shell: resolve}}
  - name: occamview-resolve
    baseline: geometric-resolve   # paired in the report against the same shell rule too
    config: {method: occamview, grid: {shell: resolve}, detector: {noise: realistic}}
