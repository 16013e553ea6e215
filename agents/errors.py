"""The agents layer's error type for bad user input (configs, run folders, weights): defined on
the floor (``infra.errors``), where the tensor-file reader raises it, and named here for the
agents layer's callers."""

from infra.errors import AgentError

__all__ = ["AgentError"]
