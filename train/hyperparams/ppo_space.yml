# PPO search space of python -m train.sweep (the default of `create --algo ppo`): data only,
# nothing in it is evaluated. Each name is a PPO argument of ppo.yml, n_envs, seed (the run
# seed) or policy_kwargs.<argument of the policy>; see train/sweep_space.py for the format.
#
# The ranges are centred on the shipped ppo.yml (whose comments say why it has its values):
# its learning rate of 1e-4 and gae_lambda 0.99 came from runs in which lin_3e-4 and 0.95
# degraded the cost late in training, and log_std_init -2.5 from LQR's small commands
# (a few % of the force limit). A trial keeps every other entry of ppo.yml (its env_wrapper
# training distribution and passive-relative reward, VecNormalize, the net).
learning_rate: {type: float, low: 3.0e-5, high: 3.0e-4, log: true}
n_steps: {type: categorical, choices: [256, 512, 1024, 2048]}
batch_size: {type: categorical, choices: [64, 128, 256, 512]}
n_epochs: {type: int, low: 3, high: 20}
gamma: {type: float, low: 0.98, high: 0.995}
gae_lambda: {type: float, low: 0.95, high: 0.995}
clip_range: {type: float, low: 0.1, high: 0.3}
policy_kwargs.log_std_init: {type: float, low: -3.5, high: -1.5}
