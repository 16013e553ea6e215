"""The error for a file or setting the user handed in that cannot be used (a config, a run
folder, a weights file). It lives on the floor because the tensor-file reader raises it; the
agents layer re-exports it as its own error type."""


class AgentError(ValueError):
    """A bad config, run folder or weights file; the message says what and how to fix it."""
