"""One run on disk: its folder, its test episodes, and the train-then-test jobs."""
