"""Config groups contributed by momallm-example-planner."""
