# srl calibrate: DDPG on the ground-truth state in one room over seeds, with the room's settings, and a
# verdict per seed and overall (solved, learning to crash, timing out, still improving, not learned) with what
# fixed comparable rooms. Writes outputs/<env>/calibrate/<name>/ (its RL runs under runs/).
#   srl calibrate env=l_shape
#   srl calibrate env=my_room hydra.searchpath=[file:///path/to/rooms] seeds=[0,1,2,3,4,5,6,7,8,9]
#   srl calibrate env=my_room rl=recommended name=recommended  (the learner setting it suggests where DDPG fails)
#   srl calibrate -m env=l_shape,large_square                   (each room a job)
defaults:
  - calibrate_schema
  - env: small_square
  - robot: waffle_pi
  - rl: ddpg
  - hydra: srl              # conf/hydra/srl.yaml: the settings every command shares
  - _self_

seeds: [0, 1, 2, 3, 4]       # the room is judged by the IQM over them: at least 5, as for any claim
name: default                 # outputs/<env>/calibrate/<name>/
solved_hits: 90               # a seed is solved at this many hits in the last 100 (or evaluation success of it
                              # in percent); the room at an IQM over seeds of this
threads: 1
overwrite: false              # replace this calibration's runs made with another config
out_root: outputs

hydra:
  help:
    app_name: srl calibrate
    header: |
      srl calibrate: does DDPG on the ground truth solve this room? A verdict per seed (solved, learning to crash,
      timing out, still improving) and a suggestion. Usage: srl calibrate [env=..] [seeds=[0,1,2,3,4]] [env.key=..] [rl=recommended]
  job:
    name: calibrate
