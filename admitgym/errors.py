"""Errors that the command line reports as one line, without a traceback."""


class AdmitgymError(Exception):
    """An expected failure: bad input, a bad file, an unreachable robot. The message says what and why."""


class ConfigError(AdmitgymError, ValueError):
    """A configuration key or value is wrong; the message names the key."""


class ProfileError(AdmitgymError, ValueError):
    """A profile file is malformed or violates the paper's conditions; the message names the field."""
