"""Errors that are the user's to fix: the CLI prints them as one line and exits with status 2."""


class UserError(Exception):
    """Bad input or an impossible request (unknown scene, no CUDA device, ...)."""


class SimulationError(RuntimeError):
    """A run that cannot go on (negative pressure, an h iteration that does not converge, a broken time
    step): the CLI prints it as one line and exits with status 1."""


class Terminated(KeyboardInterrupt):
    """SIGTERM (a batch scheduler's stop), raised where the run is, so that it stops as after Ctrl-C: the run
    record says "interrupted", every diagnostics row is written, the output lock is released."""
