# A dev probe, not the suite: mixed runs that are always a wide group walking head-on (four or
# five abreast) and someone crossing, the corner where the robot waited for the crosser in the
# group's way.
#   dompi bench encounters --split dev --family mixed --runs 40 \
#       --ranges sim/encounters/probes/group_and_crossers.yaml --out /tmp/group_and_crossers
families:
  mixed:
    families: [group, crossing]
    count: [2, 2]
  group:
    size: [4, 5]
    formation: [abreast]
    motion: [head_on]
    spacing_m: [0.7, 1.0]
