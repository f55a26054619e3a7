# Throughput-tuned variant for a 2-core machine (see docs/training.md and
# benchmarks/train_throughput.py). Identical learning settings to thesis.yml (gamma, GAE, lr,
# clip, coefficients, network, 8192 samples per update in 32 minibatches of 256, 4 epochs);
# only the layout of the rollout changes: 16 envs x 512 steps instead of 8 x 1024, so each
# policy forward pass serves twice as many env steps.
colav/MovingObstacles-v0: &fast
  n_envs: 16
  n_timesteps: !!float 2e6
  policy: MlpPolicy
  n_steps: 512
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
colav/Curriculum-v0: *fast
