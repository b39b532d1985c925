"""State representation learning: robotic priors, partner search, encoders, training."""
