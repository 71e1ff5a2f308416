"""A controller that holds one command, whatever it is (a number, NaN, a string...)."""


class Hold:
    """``update`` returns ``value`` every period."""

    def __init__(self, value):
        self.value = value

    def reset(self):
        pass

    def update(self, sample, ref):
        return self.value
