# PPO on a linear baseline plus a learnt correction (issue 20), in rl-zoo3's format:
#   python -m train.train --algo ppo --env <id> --hyperparams train/hyperparams/ppo_residual.yml
# The entries of ppo.yml for the v1 ids (the same training distribution, reward measure and
# PPO settings), with one more env_wrapper at the end: ResidualAction, whose env action is
# clip(G @ obs + scale * agent action, -1, 1), G the baseline's linear law of the observation
# (macpherson_gym.agents.lqr.baseline_gain). SB3 initialises the action head with gain 0.01,
# so the policy starts within a small fraction of the force limit of its baseline.
# - baseline: the track's linear reference, lqr on the ride track, lqr_preview on the preview
#   track (with a zero correction the policy is the baseline, bit for bit).
# - scale 1.0: the correction has the full action range and the same exploration noise
#   (log_std_init -2.5: std 0.08 of the force limit) as the pure PPO of ppo.yml, so the two
#   differ only in where the policy starts.
macpherson_gym/McPherson-v1:
  n_envs: 8
  n_timesteps: !!float 1.5e6
  policy: 'MlpPolicy'
  env_wrapper:
    - macpherson_gym.wrappers.RoadDistribution:
        road: {type: Mix, classes: [A, B, C, D], event_height_m: [0.02, 0.10], fft_size: fast,
               event_kinds: [bump, pothole, step_up, step_down, hump]}
        speed: [5.0, 30.0]
    - macpherson_gym.wrappers.PassiveRelativeReward
    - macpherson_gym.agents.residual.ResidualAction: {baseline: lqr, scale: 1.0}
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

macpherson_gym/McPhersonPreview-v1:
  n_envs: 8
  n_timesteps: !!float 1.5e6
  policy: 'MlpPolicy'
  env_wrapper:
    - macpherson_gym.wrappers.RoadDistribution:
        road: {type: Mix, classes: [A, B, C, D], event_height_m: [0.02, 0.10], fft_size: fast,
               event_kinds: [bump, pothole, step_up, step_down, hump]}
        speed: [5.0, 30.0]
    - macpherson_gym.wrappers.PassiveRelativeReward
    - macpherson_gym.agents.residual.ResidualAction: {baseline: lqr_preview, scale: 1.0}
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
