# SAC hyperparameters in rl-zoo3's format, keyed by full env id. Used by
#   python -m train.train --algo sac --env <id>
# and, unchanged, by rl-zoo3:
#   python -m rl_zoo3.train --algo sac --env <id> --gym-packages macpherson_gym \
#       --conf-file train/hyperparams/sac.yml
#
# Why these values (episodes of 1000 steps at dt = 0.01 s, reward about -0.2 to -3 per step):
# - Speed: SB3's default (one gradient step of a 256x256 net per env step) runs at ~75 steps/s
#   on 2 cores. Here 4 envs, 4 gradient steps every 2 vector steps (0.5 gradient steps per
#   transition) and 64x64 nets: ~300 steps/s on QuarterCar-v0 (0.25 per transition gave ~390
#   steps/s but learnt more slowly per step in a short comparison).
# - tau 0.01 (twice the default): half as many gradient steps per transition.
# - gamma 0.98: halves the Q magnitudes (the action's effect on Q is small beside the road's);
#   for the LQR problem of these envs a 0.98-discounted optimum costs only 0.4 % more than the
#   undiscounted one.
# - ent_coef auto from 0.1 (not 1): with rewards of order 1 the default start makes the early
#   policy needlessly noisy; 2000 warm-up steps of uniform random forces (3 kN) are enough.
# - learning_rate 3e-4, batch 256, buffer of the whole budget; VecNormalize on observations only
#   (SAC's automatic entropy coefficient adapts to the reward scale).
macpherson_gym/QuarterCar-v0:
  n_envs: 4
  n_timesteps: !!float 2e5
  policy: 'MlpPolicy'
  env_wrapper:
    - macpherson_gym.wrappers.RoadDistribution:
        road: {type: Mix, classes: [A, B, C, D], event_height_m: [0.02, 0.10]}
        speed: [5.0, 30.0]
    - macpherson_gym.wrappers.PassiveRelativeReward
    - macpherson_gym.wrappers.ActionScale: {scale: 0.333}
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 3e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  train_freq: 2
  gradient_steps: 4
  gamma: 0.98
  tau: 0.01
  ent_coef: 'auto_0.1'
  policy_kwargs: "dict(net_arch=[64, 64])"

macpherson_gym/McPherson-v0:
  n_envs: 4
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  env_wrapper:
    - macpherson_gym.wrappers.RoadDistribution:
        road: {type: Mix, classes: [A, B, C, D], event_height_m: [0.02, 0.10]}
        speed: [5.0, 30.0]
    - macpherson_gym.wrappers.PassiveRelativeReward
    - macpherson_gym.wrappers.ActionScale: {scale: 0.333}
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 3e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  train_freq: 2
  gradient_steps: 4
  gamma: 0.98
  tau: 0.01
  ent_coef: 'auto_0.1'
  policy_kwargs: "dict(net_arch=[64, 64])"
