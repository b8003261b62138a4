"""Reference law: the circuit is never closed (no current; a bare inert tether)."""


class PassiveLaw:
    """Always open."""

    name = "passive"

    def command(self, state):
        return False
