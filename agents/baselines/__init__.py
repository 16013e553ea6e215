"""What DDQNA is compared with: stable-baselines3 PPO / A2C and the classical planners."""
