# A dev probe, not the suite: every head_on run in a 1.8-2.0 m corridor (drawn between the walls'
# centre lines; the faces are 0.1 m closer), the narrowest third of what the suite draws.
#   dompi bench encounters --split dev --family head_on --runs 40 \
#       --ranges sim/encounters/probes/narrow_corridor_head_on.yaml --out /tmp/narrow
layouts:
  corridor: {width_m: [1.8, 2.0]}
families:
  head_on:
    layouts: [corridor]
