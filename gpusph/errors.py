"""Errors that are the user's to fix: the CLI prints them as one line and exits with status 2."""


class UserError(Exception):
    """Bad input or an impossible request (unknown scene, no CUDA device, ...)."""
