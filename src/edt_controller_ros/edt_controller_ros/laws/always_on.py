"""Reference law: the circuit is always closed (the uncontrolled electrodynamic tether)."""


class AlwaysOnLaw:
    """Always closed."""

    name = "always_on"

    def command(self, state):
        return True
