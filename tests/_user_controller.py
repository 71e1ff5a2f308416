"""A user's own controller for the study tests: given as "_user_controller:make"."""


class PD:
    """A plain PD on the position error with the nominal force constant (A)."""

    def __init__(self, kp, kd, limit):
        self.kp, self.kd, self.limit = kp, kd, limit
        self.prev = None

    def reset(self):
        self.prev = None

    def update(self, sample, ref):
        e = ref.x - sample.x
        d = 0.0 if self.prev is None else (e - self.prev) / 1e-3
        self.prev = e
        i = self.kp * e + self.kd * d
        lim = self.limit
        return max(-lim, min(lim, i)) if lim is not None else i


def make(context, kp=3000.0, kd=40.0):
    """factory(context, **options) -> controller, as a study calls it."""
    return PD(kp, kd, context.current_limit)
