"""The Double DQN learner: settings, network, replay, update, the stepped trainer, test policy, checkpoints."""
