# The paper's MP3D protocol for users with the data: import each scene first (occamview scene import mp3d --dir /data/mp3d/<id> --scene <id> -o scenes/mp3d/<id>); 680x1200 camera, surface_dist 0.3 m.
name: paper-mp3d
scenes:
  - {name: GdvgFV5R1Z5, dir: scenes/mp3d/GdvgFV5R1Z5}
  - {name: gZ6f7yhEvPG, dir: scenes/mp3d/gZ6f7yhEvPG}
  - {name: HxpKQynjfin, dir: scenes/mp3d/HxpKQynjfin}
  - {name: pLe4wQe7qrG, dir: scenes/mp3d/pLe4wQe7qrG}
  - {name: YmJkqBEsHnH, dir: scenes/mp3d/YmJkqBEsHnH}
budgets: [40, 80, 120, 160, 200]
seeds: [0, 500, 1000, 1500, 1999]
config:
  width: 1200
  height: 680
  hfov_deg: 90.0
  info_gain: {downscale: 4}
  grid: {surface_dist_m: 0.3}
methods:
  - name: geometric
    config: {method: geometric}
  - name: occamview
    # point detector.type at your open-vocabulary detector (external) to match the paper
    config: {method: occamview, detector: {noise: realistic}}
