"""Training of the TSK rule sets: ANFIS hybrid rule, its robust variant, pruning.

:func:`train` is the whole procedure of :class:`~testbed.fuzzy.FuzzyFrictionModel`
(``training="hybrid"`` or ``"robust"``): consequents by (weighted) least
squares, premises by Levenberg-Marquardt steps, a seeded validation hold-out
with early stopping, validation pruning, then the consequents re-solved on all
samples.  The robust weights (Huber, Tukey bisquare) take their scale from
:func:`testbed.stats.mad_scale`.
"""

from __future__ import annotations

import numpy as np

from ..stats import mad_scale
from .rules import block_input, design, predict, set_theta

__all__ = ["train", "TRAININGS"]

TRAININGS = ("hybrid", "robust", None)
_HUBER_K = 1.345            # Huber tuning constant (95 % efficiency at the normal law)
_BISQUARE_C = 4.685         # Tukey bisquare constant (95 % efficiency at the normal law)


# --------------------------------------------------------------------------- robust weights
def _scale(r):
    """Robust residual scale (N): :func:`~testbed.stats.mad_scale`, else the std (>= 1e-12)."""
    s = mad_scale(r)
    return s if s > 0.0 else max(float(np.std(r)), 1e-12)


def _huber_weights(r, k):
    ar = np.abs(r)
    return np.where(ar <= k, 1.0, k / np.maximum(ar, 1e-300))


def _bisquare_weights(r, c):
    t = r / c
    return np.where(np.abs(t) < 1.0, (1.0 - t * t) ** 2, 0.0)


def _bisquare_loss(r, c):
    """Mean Tukey bisquare loss (bounded: an outlier adds at most c^2 / 6)."""
    t2 = np.minimum((r / c) ** 2, 1.0)
    return float(np.mean(c * c / 6.0 * (1.0 - (1.0 - t2) ** 3)))


def _huber(r):
    return _huber_weights(r, _HUBER_K * _scale(r))


def _bisquare(r):
    return _bisquare_weights(r, _BISQUARE_C * _scale(r))


# --------------------------------------------------------------------------- forward / backward
def lse(blocks, v, x, f, w):
    """Weighted least squares of all consequents given the premises (ANFIS forward pass).

    Writes the consequents into ``blocks`` and returns the residuals (N).
    """
    Z = design(blocks, v, x)
    sw = np.sqrt(w)
    A = Z * sw[:, None]
    # a tiny ridge (1e-9 of the mean diagonal) only guards against rank loss
    lam = 1e-9 * max(float(np.mean(np.sum(A * A, axis=0))), 1e-300)
    theta = np.linalg.solve(A.T @ A + lam * np.eye(A.shape[1]), A.T @ (f * sw))
    set_theta(blocks, theta)
    return Z @ theta - f


def _premise_jacobian(blocks, v, x):
    """dF/d(c_j, log a_j) for every rule, (n, 2M); consequents held fixed."""
    n = v.size
    J = np.zeros((n, 2 * sum(bl.m for bl in blocks)))
    k = 0
    for bl in blocks:
        m = bl.m
        u_all = block_input(bl, v, x)
        idx = bl.active(u_all)
        if not idx.size:
            k += 2 * m
            continue
        ua = u_all[idx]
        mu, nmu = bl.memberships(ua)
        alpha = mu.sum(axis=1)
        y = ua[:, None] * bl.p1[None, :] + bl.p0[None, :]          # rule outputs
        Fk = (nmu * y).sum(axis=1)
        u = (ua[:, None] - bl.c[None, :]) / bl.a[None, :]
        au = np.abs(u)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            # dmu/dc = mu^2 2b |u|^(2b-1) sign(u) / a ; dmu/dlog a = mu^2 2b |u|^(2b)
            g = mu * mu * 2.0 * bl.b[None, :] * np.power(au, 2.0 * bl.b[None, :] - 1.0)
        g = np.nan_to_num(g, nan=0.0, posinf=0.0)
        dF_dmu = (y - Fk[:, None]) / alpha[:, None]
        J[idx, k:k + m] = dF_dmu * g * np.sign(u) / bl.a[None, :]
        J[idx, k + m:k + 2 * m] = dF_dmu * g * au
        k += 2 * m
    return J


def _get_premises(blocks):
    return np.concatenate([np.concatenate([bl.c, np.log(bl.a)]) for bl in blocks])


def _set_premises(blocks, q):
    k = 0
    for bl in blocks:
        m = bl.m
        span = max(bl.hi - bl.lo, 1e-12)
        bl.c = np.clip(q[k:k + m], bl.lo, bl.hi)
        bl.a = np.clip(np.exp(q[k + m:k + 2 * m]), 1e-3 * span, 2.0 * span)
        k += 2 * m


def _copy(blocks):
    return [b.copy() for b in blocks]


# --------------------------------------------------------------------------- training
def train(blocks, data, *, training, epochs, validation_fraction, seed, patience,
          prune_tolerance):
    """Train the rule sets on ``data`` (see :class:`~testbed.fuzzy.FuzzyFrictionModel`).

    Parameters
    ----------
    blocks : list of RuleSet
        Start (the LLP rules); their consequents are overwritten by the first
        least-squares pass, their premises are not changed.
    data : FrictionData
        All samples; a seeded ``validation_fraction`` of them is held out
        when there are at least 10.
    training : {"hybrid", "robust"}
        Least squares, or IRLS with Huber then bisquare weights.
    epochs, patience : int
        Maximum epochs (>= 0); epochs without validation improvement before
        stopping (>= 1).
    validation_fraction : float
        In [0, 0.5].
    seed : int
        Seed of the validation split.
    prune_tolerance : float or None
        Relative validation-error increase accepted when pruning a rule.

    Returns
    -------
    tuple
        ``(blocks, history, validation_error)``: the trained rule sets, a list
        of ``(epoch, training RMSE, validation error)`` and the validation
        error of the selected parameters (None without hold-out).
    """
    robust = training == "robust"
    if validation_fraction > 0.0 and len(data) >= 10:
        n = len(data)
        n_val = int(round(validation_fraction * n))
        if n_val < 2 or n - n_val < 2:
            raise ValueError(
                f"validation_fraction must leave at least 2 samples on each side of the "
                f"split: with {n} samples use a value in [{2.5 / n:.3g}, 0.5], or 0 for no "
                f"hold-out, got {validation_fraction!r} ({n_val} validation samples)")
        train_set, val = data.train_validation_split(validation_fraction, seed=seed)
    else:
        train_set, val = data, None
    v, x, f = train_set.v, train_set.x, train_set.f
    w = np.ones(f.size)
    history = []

    def fit_consequents(bl, weights):
        return lse(bl, v, x, f, weights)

    r = fit_consequents(blocks, w)
    if robust:                                  # Huber IRLS passes before training
        for _ in range(3):
            w = _huber(r)
            r = fit_consequents(blocks, w)
    # fixed scale of the robust validation loss, so that epochs compare
    c_val = _BISQUARE_C * _scale(r)

    def val_error(bl):
        if val is None:
            return None
        rv = predict(bl, val.v, val.x) - val.f
        return _bisquare_loss(rv, c_val) if robust else float(np.sqrt(np.mean(rv * rv)))

    def train_loss(res, weights):
        return float(np.sum(weights * res * res))

    best = _copy(blocks)
    best_val = val_error(blocks)
    history.append((0, float(np.sqrt(np.mean(r * r))), best_val))
    lam = 1e-2
    stall = 0
    for epoch in range(1, epochs + 1):
        if robust:                              # IRLS, redescending: outliers weigh 0
            w = _bisquare(r)
        # backward pass: one damped Gauss-Newton (LM) step on the premises
        J = _premise_jacobian(blocks, v, x)
        g = J.T @ (w * r)
        H = (J * w[:, None]).T @ J
        dH = np.diag(H).copy()
        dH[dH <= 0] = 1e-12
        q0 = _get_premises(blocks)
        L0 = train_loss(r, w)
        accepted = False
        for _ in range(6):
            try:
                dq = -np.linalg.solve(H + lam * np.diag(dH), g)
            except np.linalg.LinAlgError:
                lam *= 10.0
                continue
            trial = _copy(blocks)
            _set_premises(trial, q0 + dq)
            rt = fit_consequents(trial, w)       # forward pass: LSE at the new premises
            if train_loss(rt, w) < L0:
                blocks, r = trial, rt
                lam = max(lam / 3.0, 1e-9)
                accepted = True
                break
            lam *= 4.0
        ve = val_error(blocks)
        history.append((epoch, float(np.sqrt(np.mean(r * r))), ve))
        if val is None:
            best = _copy(blocks)
        elif ve < best_val:
            best, best_val, stall = _copy(blocks), ve, 0
        else:
            stall += 1
        if stall >= patience or not accepted and lam > 1e8:
            break

    blocks = best
    if val is not None and prune_tolerance is not None:
        blocks, best_val = _prune(blocks, fit_consequents, w, val_error, best_val,
                                  prune_tolerance)

    # final consequents on all samples at the selected premises
    v, x, f = data.v, data.x, data.f
    r = lse(blocks, v, x, f, np.ones(f.size))
    if robust:
        for _ in range(3):                      # Huber IRLS
            r = lse(blocks, v, x, f, _huber(r))
        for _ in range(3):                      # then redescending: outliers get weight 0
            r = lse(blocks, v, x, f, _bisquare(r))
    return blocks, history, best_val


def _prune(blocks, fit_consequents, w, val_error, best_val, tolerance):
    """Remove, one at a time, the rule whose removal costs least validation error.

    A removal is accepted while the validation error stays within
    ``best_val * (1 + tolerance)``; a rule set keeps at least one rule.
    """
    while True:
        cand = None
        for bi, bl in enumerate(blocks):
            if bl.m <= 1:
                continue
            for j in range(bl.m):
                trial = _copy(blocks)
                trial[bi].subset(np.arange(bl.m) != j)
                fit_consequents(trial, w)
                ve = val_error(trial)
                if ve <= best_val * (1.0 + tolerance) and (cand is None or ve < cand[0]):
                    cand = (ve, trial)
        if cand is None:
            return blocks, best_val
        best_val = min(best_val, cand[0])
        blocks = cand[1]
