# PPO hyperparameters in rl-zoo3's format, keyed by full env id. Used by
#   python -m train.train --algo ppo --env <id>
# and, unchanged, by rl-zoo3:
#   python -m rl_zoo3.train --algo ppo --env <id> --gym-packages macpherson_gym \
#       --conf-file train/hyperparams/ppo.yml
#
# Why these values (episodes of 1000 steps at dt = 0.01 s, reward about -0.2 to -3 per step):
# - gamma 0.99 (a 1 s horizon): for the LQR problem of these envs a 0.99-discounted optimum costs
#   only 0.1 % more than the undiscounted one (0.98: 0.4 %), and it keeps the return variance low.
# - log_std_init -2.5: LQR's commands are only 0.02-0.08 of the force limit (RMS), so SB3's
#   default exploration (std 1 = 3 kN) would drown the signal; std 0.08 is of the same order.
# - 8 envs x 1024 steps = 8192 steps (8 episodes) per update, minibatches of 256, 10 epochs:
#   the road makes returns noisy, so larger batches; linear learning-rate decay to settle on
#   the optimum.
# - VecNormalize on observations and rewards (the per-step cost varies tenfold between roads).
# - Two tanh layers of 64: the optimal controller on QuarterCar-v0 is linear in the state.
macpherson_gym/QuarterCar-v0:
  n_envs: 8
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-2.5, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

macpherson_gym/McPherson-v0:
  n_envs: 8
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-2.5, activation_fn=nn.Tanh, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
