# PPO hyperparameters of thesis Table 3.3.1, in rl-zoo3 format (keyed by env id), so that
# `python -m rl_zoo3.train --algo ppo --env colav/MovingObstacles-v0 --conf-file <this file>
#  --gym-packages colav` trains the same agent as `colav train --hyperparams thesis`.
#
#   gamma 0.999 | T = 1024 steps per env per update | N_A = 8 parallel actors
#   N_MB = 32 minibatches -> batch_size = 8 * 1024 / 32 = 256
#   learning rate 2e-4 (constant) | GAE lambda 0.95 | c1 = vf_coef 0.5 | c2 = ent_coef 0.01
#   clip 0.2 | separate 2x64 tanh MLPs for policy and value (thesis §3.3)
#   n_epochs = 4: the table's "K = 10^6 training epochs" is not an epoch count (it reads like a
#   timestep budget); both gym-auv forks the thesis trained with used noptepochs = 4
#   (anchor-gym-auv.md §6), so 4 is what the thesis agents actually saw.
#   n_timesteps 2e6: the thesis stopped after ~4000 episodes without collisions for 500
#   episodes; colav's --stop-rule option reproduces that rule, 2e6 steps is the upper budget.
colav/MovingObstacles-v0: &thesis
  n_envs: 8
  n_timesteps: !!float 2e6
  policy: MlpPolicy
  n_steps: 1024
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
# The training mixture (colav.envs.curriculum) uses the same settings.
colav/Curriculum-v0: *thesis
# The v2 scenario mix (colav.scenarios.mixed, issue [2.7]) uses the same settings.
colav/Mixed-v0: *thesis
