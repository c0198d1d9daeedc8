# The selector's acceptance check: Studio and two single rooms, seeds 0 and 500, both
# methods under both shell rules, default configs (what `occamview run --method M` runs).
name: selector-check
scenes:
  - {name: studio, home: Studio}
  - {name: round_living, home: 1BedroomApartmentWithRoundWall, room: "Living room"}
  - {name: 2br_bedroom1, home: 2BedroomApartment, room: "Bedroom #1"}
budgets: [40, 80, 120, 160, 200]
seeds: [0, 500]
methods:
  - name: geometric-activegamer
    config: {method: geometric, grid: {shell: activegamer}}
  - name: occamview-activegamer
    baseline: geometric-activegamer
    config: {method: occamview, grid: {shell: activegamer}}
  - name: geometric-resolve
    config: {method: geometric, grid: {shell: resolve}}
  - name: occamview-resolve
    baseline: geometric-resolve
    config: {method: occamview, grid: {shell: resolve}}
