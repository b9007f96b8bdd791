"""The smallest training run the tests train (``waterrunner train`` / ``training/ppo.py``
arguments): 2 robots x 64 steps x 2 rollouts = 256 env steps, one epoch per update, evaluated
every 128 steps on 2 episodes of at most 20 steps, no progress bar. Each test adds what it
checks (checkpoints, the reward)."""

TINY_RUN = [
    "--timesteps",
    "256",
    "--num-envs",
    "2",
    "--hyperparam",
    "n_steps=64",
    "--hyperparam",
    "batch_size=64",
    "--hyperparam",
    "n_epochs=1",
    "--eval-freq",
    "128",
    "--eval-episodes",
    "2",
    "--env-kwarg",
    "max_episode_steps=20",
    "--no-progress",
]
