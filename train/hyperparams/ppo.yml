# PPO hyperparameters in rl-zoo3's format, keyed by full env id. Used by
#   python -m train.train --algo ppo --env <id>
# and, unchanged, by rl-zoo3:
#   python -m rl_zoo3.train --algo ppo --env <id> --gym-packages macpherson_gym \
#       --conf-file train/hyperparams/ppo.yml
#
# Why these values (episodes of 1000 steps at dt = 0.01 s):
# - env_wrapper (applied in order, to the training and the evaluation envs, as rl-zoo3 does):
#   RoadDistribution, the training distribution: ISO 8608 classes A-D, one bump or pothole of
#   2-10 cm in 30 % of the episodes, speeds 5-30 m/s; it covers the comparison suite's conditions
#   (whose road seeds it never uses). The env default (classes A-C, events up to 8 cm, 10-30 m/s)
#   left class D and the 10 cm bump at 5 m/s outside what the policy had seen.
#   PassiveRelativeReward: each reward is divided by the passive car's mean cost on
#   the same episode, so the return is minus the episode's cost ratio to passive, the suite's own
#   measure. Without it a class D road costs ~64 times a class A road at the same speed and the
#   gradient ignores smooth roads. Evaluations during training use the same measure.
# - gamma 0.99 (a 1 s horizon): for the LQR problem of these envs a 0.99-discounted optimum costs
#   only 0.1 % more than the undiscounted one.
# - gae_lambda 0.99 and a constant learning rate of 1e-4: with gae_lambda 0.95 and lin_3e-4 the
#   evaluation cost fell to near LQR's by 0.2 M steps and then rose steadily (to 1.7 times it at
#   1 M on QuarterCar-v0, with the learning rate decaying); the critic explains only ~40 % of
#   the return variance (the road ahead is unknown), so a short GAE horizon biases the
#   advantages. With 0.99 and 1e-4 the cost stays within ~2 % of its best over 0.6 M steps.
# - log_std_init -2.5: LQR's commands are only 0.02-0.08 of the force limit (RMS), so SB3's
#   default exploration (std 1 = 3 kN) would drown the signal; std 0.08 is of the same order.
# - 8 envs x 1024 steps = 8192 steps (8 episodes) per update, minibatches of 256, 10 epochs.
# - VecNormalize on observations and rewards.
# - Two tanh layers of 64: the optimal controller on QuarterCar-v0 is linear in the state; the
#   hidden layers leave room for the force limit and bump stops of McPherson-v0.
macpherson_gym/QuarterCar-v0:
  n_envs: 8
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  env_wrapper:
    - macpherson_gym.wrappers.RoadDistribution:
        road: {type: Mix, classes: [A, B, C, D], event_height_m: [0.02, 0.10]}
        speed: [5.0, 30.0]
    - macpherson_gym.wrappers.PassiveRelativeReward
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.99
  learning_rate: !!float 1e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-2.5, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

macpherson_gym/McPherson-v0:
  n_envs: 8
  n_timesteps: !!float 1.5e6
  policy: 'MlpPolicy'
  env_wrapper:
    - macpherson_gym.wrappers.RoadDistribution:
        road: {type: Mix, classes: [A, B, C, D], event_height_m: [0.02, 0.10]}
        speed: [5.0, 30.0]
    - macpherson_gym.wrappers.PassiveRelativeReward
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.99
  learning_rate: !!float 1e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-2.5, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

# v1 ids (the ride track McPherson-v1, the preview track McPhersonPreview-v1): the v0 entry's
# hyperparameters and training distribution (classes A-D, an event of 2-10 cm in 30 % of the
# episodes, 5-30 m/s), with the v1 road synthesis: fft_size fast (the v1 default; the v0 FFT
# lengths are ~20x slower to synthesise) and the v1 event kinds (steps and humps besides bumps
# and potholes), so that training sees the kinds of event the v1 suite scores. The Mix given
# here replaces the env's v1 road at every reset (RoadDistribution), so both must be spelt out.
macpherson_gym/McPherson-v1: &mcpherson_v1
  n_envs: 8
  n_timesteps: !!float 1.5e6
  policy: 'MlpPolicy'
  env_wrapper:
    - macpherson_gym.wrappers.RoadDistribution:
        road: {type: Mix, classes: [A, B, C, D], event_height_m: [0.02, 0.10], fft_size: fast,
               event_kinds: [bump, pothole, step_up, step_down, hump]}
        speed: [5.0, 30.0]
    - macpherson_gym.wrappers.PassiveRelativeReward
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.99
  learning_rate: !!float 1e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-2.5, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

# the preview track (50 preview heights, 0.5 s ahead): the ride track's entry
macpherson_gym/McPhersonPreview-v1: *mcpherson_v1
