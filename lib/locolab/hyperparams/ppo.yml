# PPO for locolab/SnakeTracking-v0 (RL tracking paper, Sec. II.B and III). Keys are SB3 PPO arguments,
# except: total_timesteps, n_envs, lr (schedule), net_arch, activation (policy_kwargs).
algo: PPO
total_timesteps: 1000000
n_envs: 2              # two environments in one process, 1024 steps each = the paper's 2048-step rollouts
n_steps: 1024
batch_size: 64
n_epochs: 10
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
lr: {initial: 3.0e-4, final: 3.0e-5, switch_at: 750000}
net_arch: [64, 64]
activation: tanh
log_every: rollout     # one logged mean episodic reward per 2048-step rollout (489 over 1e6 steps)
