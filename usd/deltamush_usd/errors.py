"""The one exception type the adapter raises for problems a user can fix."""


class AdapterError(Exception):
    """Bad input, a missing library or a failed library call, with a message for the user.

    The command line prints the message and exits with status 1; nothing else in the
    package turns it into a traceback.
    """
