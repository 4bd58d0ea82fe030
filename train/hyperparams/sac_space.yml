# SAC search space of python -m train.sweep (the default of `create --algo sac`): data only,
# nothing in it is evaluated. Each name is a SAC argument of sac.yml, n_envs, seed (the run
# seed) or policy_kwargs.<argument of the policy>; see train/sweep_space.py for the format.
#
# The ranges are centred on the shipped sac.yml (whose comments say why it has its values):
# learning rate 3e-4, batch 256, tau 0.01 with 4 gradient steps every 2 vector steps, gamma
# 0.98 (0.95 already costs 3.6 % more on the LQR problem of QuarterCar-v0), nets of 64 x 64.
# A trial keeps every other entry of sac.yml (its env_wrapper training distribution,
# passive-relative reward and action scale, VecNormalize, ent_coef auto).
learning_rate: {type: float, low: 1.0e-4, high: 1.0e-3, log: true}
batch_size: {type: categorical, choices: [128, 256, 512]}
tau: {type: float, low: 0.005, high: 0.02, log: true}
gamma: {type: float, low: 0.97, high: 0.99}
gradient_steps: {type: int, low: 1, high: 8}
policy_kwargs.net_arch: {type: categorical, choices: [[64, 64], [128, 128], [256, 256]]}
