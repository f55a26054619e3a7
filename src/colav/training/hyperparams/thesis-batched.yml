# The thesis PPO settings (thesis.yml, Table 3.3.1) laid out for colav's batched vector env:
# the same 8,192-sample updates, 4 epochs and 32 minibatches of 256, from 64 envs x 128 steps
# instead of 8 envs x 1024 steps. The batched core steps 64 members in about the time it steps
# a few single envs (docs/performance.md), so this layout trains several times faster; the GAE
# horizon per rollout is 128 steps (bootstrapped from the value function beyond it) instead of
# 1024, which is the one difference in what the learner sees.
colav/MovingObstacles-v0: &thesis_batched
  n_envs: 64
  n_timesteps: !!float 2e6
  policy: MlpPolicy
  n_steps: 128
  batch_size: 256
  n_epochs: 4
  gamma: 0.999
  gae_lambda: 0.95
  learning_rate: !!float 2e-4
  ent_coef: 0.01
  vf_coef: 0.5
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)"
colav/Curriculum-v0: *thesis_batched
# the v2 scenario mix (colav.scenarios.mixed, issue [2.7]): the same settings
colav/Mixed-v0: *thesis_batched
