# A dev probe, not the suite: someone faster starting close behind and close beside the robot's
# line, the corner of overtaken where the eval misses lie.
#   dompi bench encounters --split dev --family overtaken --runs 40 \
#       --ranges sim/encounters/probes/overtaken_close_behind.yaml --out /tmp/close_behind
families:
  overtaken:
    offset_m: [0.45, 0.6]
    speed_mps: [1.3, 1.5]
    start_behind_m: [1.2, 1.5]
