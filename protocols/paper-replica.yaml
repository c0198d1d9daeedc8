# The paper's Replica protocol for users with the data: import each scene first (occamview scene import replica --dir /data/replica/<id> -o scenes/replica/<id>); 680x1200 camera, surface_dist 0.5 m.
name: paper-replica
scenes:
  - {name: room0, dir: scenes/replica/room0}
  - {name: room1, dir: scenes/replica/room1}
  - {name: room2, dir: scenes/replica/room2}
  - {name: office0, dir: scenes/replica/office0}
  - {name: office1, dir: scenes/replica/office1}
  - {name: office2, dir: scenes/replica/office2}
  - {name: office3, dir: scenes/replica/office3}
  - {name: office4, dir: scenes/replica/office4}
budgets: [40, 80, 120, 160, 200]
seeds: [0, 500, 1000, 1500, 1999]
config:
  width: 1200
  height: 680
  hfov_deg: 90.0
  info_gain: {downscale: 4}
  grid: {surface_dist_m: 0.5}
methods:
  - name: geometric
    config: {method: geometric}
  - name: occamview
    # point detector.type at your open-vocabulary detector (external) to match the paper
    config: {method: occamview, detector: {noise: realistic}}
