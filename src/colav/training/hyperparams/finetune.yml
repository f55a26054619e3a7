# Fine-tuning stages (docs/agents.md): thesis Table 3.3.1 (thesis.yml) with the learning rate
# cut by 4 to 5e-5. Why: with the thesis' constant 2e-4, the stage-3 risk run's crossing-from-
# port rate swung between 15 % and 97 % from one 250 k-step checkpoint to the next, so a
# checkpoint was a draw from that swing rather than a converged policy. Used with
# --init-model, which starts from a trained actor and critic. Not a thesis setting.
colav/Curriculum-v0: &finetune
  n_envs: 8
  n_timesteps: !!float 2e6
  policy: MlpPolicy
  n_steps: 1024
  batch_size: 256
  n_epochs: 4
  gamma: 0.999
  gae_lambda: 0.95
  learning_rate: !!float 5e-5
  ent_coef: 0.01
  vf_coef: 0.5
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh)"
colav/MovingObstacles-v0: *finetune
