# The thesis' own set-up, as Wingman config keys:
#   wingman compare --preset thesis --out OUT       the thesis' protocol (the compare section below)
#   wingman compare --algos ddqn --preset thesis    Wingman's DDQN through the same protocol
#   wingman train --config deploy/presets/thesis.yaml --set scenarios.places=[middle]   one run
# Every key below exists in `wingman train --print-config`; keys not listed keep the defaults.
env:
  observation: thesis      # eq. 6.1: the slave's position relative to the goal (3 values)
  collision: path          # the static tube: keep master_separation from every point of the master's path
  master_separation: 2.0   # thesis: 2 cells
network:
  preset: thesis           # fig. 6.3: 84 then 32 ReLU units, one Q output per action
  head: q
dqn:                       # table 4.1
  gamma: 0.95              # discount factor
  reward_scale: 1.0        # the raw +150 / -100 rewards in the target (Wingman's default scales by 0.01)
  learning_rate: 0.001     # Adam's usual step (the thesis gives none; Wingman's default is 3e-4)
  batch_size: 32           # mini-batch size
  loss: mse                # eq. 4.1: the squared TD error
  target_update: soft
  tau: 0.001               # target smooth factor
  target_update_every: 1   # target update frequency
replay:                    # table 4.1: one uniform buffer of 1,000,000 transitions
  capacity: 1000000
  n_step: 1
  prioritized: false
explore:                   # eq. 6.8: eps <- max(0.05, eps (1 - beta)) after every episode
  schedule: episode_decay
  epsilon_start: 1.0
  epsilon_decay: 0.0055    # the thesis tried 0.0050, 0.0055, 0.0057
  epsilon_min: 0.05
train:
  algo: ddqn               # the thesis compared DQN and Double DQN; its 749 / 251 result is taken here as Double DQN's
  # The thesis trained 3000 episodes; the trainer's budget is in environment steps. Episodes
  # here last about 50 steps on average over training (paths of 35-70 cells at one cell per step,
  # early episodes ending sooner in collisions), so 3000 episodes are about 150,000 steps.
  budget: 150000
launch:
  exploration: config      # over DDS too: eq. 6.8 in every worker, not Ape-X's fixed eps_i
scenarios:                 # ch. 6: one map, one master path and goal, a random start every episode
  mode: library
  train_maps: ["city:seed=1"]
  train_per_place: 60      # 60 training starts on the place's setup (a second setup only when
  starts_per_setup: 60     # the first has fewer start cells), sharing its master path and goal
  max_attempts: 3000       # start samples per setup (and per pass over it for the test starts)
  held_out: 1000           # the test starts (fig. 6.8): every other start cell of the setup,
  held_out_at_most: true   # each once, up to 1000 (40 to 400 cells, by place and seed)
compare:                   # the protocol `wingman compare --preset thesis` runs
  algos: []                # the preset's own row only (--algos adds rows through the same protocol)
  split_places: true       # one setup per conflict place, each trained and tested apart
  sweep: "explore.epsilon_decay=0.0050,0.0055,0.0057"   # figs. 6.6-6.7
  seeds: 5
  budget: 150000
  transport: inproc        # one agent acting and learning in one process, as the thesis' agent
  eval_episodes: 1000      # all the test starts: the report scales 749 / 251 to their number
eval:
  set: train               # periodic evaluations on the training starts (the thesis has no validation set)
  tiers: [T1]              # the thesis' test: the test starts of the training setup, with the baselines
