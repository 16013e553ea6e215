"""The agents layer's error type for bad user input (configs, run folders, weights)."""


class AgentError(ValueError):
    """A bad config, run folder or weights file; the message says what and how to fix it."""
