# SAC hyperparameters in rl-zoo3's format, keyed by full env id. Used by
#   python -m train.train --algo sac --env <id>
# and, unchanged, by rl-zoo3:
#   python -m rl_zoo3.train --algo sac --env <id> --gym-packages macpherson_gym \
#       --conf-file train/hyperparams/sac.yml
#
# Why these values (episodes of 1000 steps at dt = 0.01 s):
# - env_wrapper: the PPO file's training distribution and passive-relative reward (see there),
#   then ActionScale 0.333: the agent's [-1, 1] spans +-1 kN of the 3 kN actuator. SAC explores
#   a fixed share of its action range (its entropy target, std ~0.09); over +-3 kN the warm-up's
#   uniform forces cost ~50 times the passive car and, later, the entropy coefficient grew to ~4
#   (the critic punishing the noise), swamping a reward of order 1. LQR's RMS command is
#   60-250 N, so +-1 kN leaves room for bumps.
# - Speed: SB3's default (one gradient step of a 256x256 net per env step) runs at ~75 steps/s
#   on 2 cores. Here 4 envs, 4 gradient steps every 2 vector steps (0.5 gradient steps per
#   transition) and 64x64 nets: ~300 steps/s on QuarterCar-v0.
# - tau 0.01 (twice the default): half as many gradient steps per transition.
# - gamma 0.98: for the LQR problem of QuarterCar-v0 a 0.98-discounted optimum costs 0.6 % more
#   than the undiscounted one (0.95: 3.6 %, 0.9: 20 %, measured with discounted LQR gains).
# - ent_coef auto from 0.1 and the default target entropy. Tried and worse in 100 k-step runs
#   on QuarterCar-v0: a lower target entropy (-2.5, -3.5: the policy pushes its mean into
#   the tanh's saturation to shed entropy, bang-bang forces), n-step returns (n_steps 10 or 20:
#   3.5-4.7 times passive), a fixed ent_coef of 0.005, and gSDE (1.2 times passive at 70 k).
# - learning_rate 3e-4, batch 256, buffer of the whole budget; VecNormalize on observations only.
macpherson_gym/QuarterCar-v0:
  n_envs: 4
  n_timesteps: !!float 1e5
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
  n_timesteps: !!float 1e5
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
