"""DDPG and the train-rl loop (thesis 2.1.3, 4.2.1, algorithm 5)."""
