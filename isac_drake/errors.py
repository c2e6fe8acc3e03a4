"""The one base class of the errors a user can fix.

An `IsacError` says what is wrong with the user's input (a file, a folder,
an option, a scenario) in words the user can act on; the command line
prints its message as one line and exits with status 2. Any other exception
is a bug and propagates with its traceback. Every layer may raise it: this
module imports nothing.
"""


class IsacError(Exception):
    """A user mistake or an unusable input; the message says which and why."""


class UnknownNameError(IsacError, KeyError):
    """A name that is not there (a channel, an episode, a signal set); a
    KeyError too, but its message prints without KeyError's quotes."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""
