# Both methods under each shell rule (backbone.md section 3) at f160 on the rooms set.
name: ablation-shell-rooms
scenes:
  - {name: round_living, home: 1BedroomApartmentWithRoundWall, room: "Living room"}
  - {name: 2br_bedroom1, home: 2BedroomApartment, room: "Bedroom #1"}
  - {name: bow_living, home: 2BedroomApartmentWithBowWindow, room: "Living room"}
  - {name: 3br_kitchen, home: 3BedroomApartment, room: "Kitchen"}
  - {name: basement_living, home: 2BedroomHouseWithBasement, room: "Living room"}
  - {name: attic_bedroom1, home: 3BedroomHouseWithAttic, room: "Bedroom #1"}
  - {name: mezzanine_office, home: 3BedroomHouseWithMezzanine, room: "Office"}
  - {name: 4br_kitchen, home: 4BedroomHouse, room: "Kitchen"}
budgets: [160]
seeds: [0, 500, 1000, 1500, 1999]
config:
  grid: {surface_dist_m: 0.5}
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
