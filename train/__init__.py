"""Training with Stable-Baselines3: :mod:`train.train` (the CLI), :mod:`train.export` (to the
torch-free ``.npz`` schema of :mod:`macpherson_gym.agents.policy`), :mod:`train.curves`
(learning curves), with hyperparameters in rl-zoo3's YAML format in ``train/hyperparams/``
(:mod:`train.config`)."""
