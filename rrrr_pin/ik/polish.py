"""Finishing a Newton attempt on the workspace shells, where the Jacobian is singular.

On a shell the LM step stalls or crawls (a fold: the residual is radial, second order in the
joints). :func:`polish_shell` continues from where an attempt stopped: Newton with the
second-order term (saddle-free), the plain and doubled Gauss-Newton steps, and a fold step
that uses J where the residual no longer resolves the joints. Radians and metres.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = ["POLISH_STEPS", "POLISH_FAILS", "polish_shell"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

POLISH_STEPS = 40
"""Iteration cap of :func:`polish_shell`."""
POLISH_FAILS = 4
"""Consecutive steps without a lower residual after which :func:`polish_shell` stops."""
_FD_STEP = 1e-7
"""rad (or m): the forward-difference step of the second-order term in :func:`polish_shell`."""


def polish_shell(model, data, frame, target, q, tol2, noise2, lower, upper, steps=POLISH_STEPS):
    """Finish an attempt at a fold (a workspace shell) where LM stalls, crawls or stops early.

    Three kinds of candidate step, of which the one with the lowest residual is taken:

    * Newton on phi = |e|^2 / 2 with the second-order term, H = J^T J - sum_i e_i d2FK_i
      (forward differences of J), made positive by |eigenvalues| (saddle-free) plus mu;
    * the Gauss-Newton (pinv) step, and the doubled one (Newton's step for a double root);
    * at a singular J (a shell), the fold step: Newton on the two conditions of a point on
      the fold, the residual off the null direction u vanishes and u^T J = 0 (there the
      residual, quadratic in the joints, no longer resolves them, but J still does). It is
      taken when it does not raise the residual above the noise ``noise2`` and lowers
      |J^T u|: it brings a stretched or folded arm to exactly stretched or folded.

    Stops after POLISH_FAILS steps without progress (or ``steps``). Returns (q, err2, iterations).
    """
    nv = model.nv
    simple = model.nq == nv
    compute = pin.computeFrameJacobian

    def moved(q, dq):
        out = q + dq if simple else pin.integrate(model, q, dq)
        if lower is not None:
            np.clip(out, lower, upper, out=out)
        return out

    def error(q):
        pin.forwardKinematics(model, data, q)
        e = target - pin.updateFramePlacement(model, data, frame).translation
        return e, float(e @ e)

    def jacobian(q):
        return compute(model, data, q, frame, _LWA).reshape(6, nv)[:3].copy()  # (6,) when nv = 1 (eigenpy)

    q = np.array(q, dtype=float)
    e, err2 = error(q)
    jac = jacobian(q)
    mu, fails, it = 0.0, 0, 0
    for it in range(1, steps + 1):  # noqa: B007 (it is returned)
        if fails >= POLISH_FAILS or err2 == 0.0:
            break
        sing_u, sing, _ = np.linalg.svd(jac)
        top = float(sing[0]) or 1.0
        u = sing_u[:, -1] if len(sing) == 3 else None
        singular = u is not None and sing[-1] < 1e-3 * top
        g = jac.T @ e
        second_e = np.empty((nv, nv))
        second_u = np.empty((nv, nv))
        ju = jac.T @ u if singular else None
        for k in range(nv):
            dk = np.zeros(nv)
            dk[k] = _FD_STEP
            jk = compute(model, data, q + dk if simple else pin.integrate(model, q, dk), frame, _LWA).reshape(6, nv)[:3]
            second_e[:, k] = (jk.T @ e - g) / _FD_STEP
            if singular:
                second_u[:, k] = (jk.T @ u - ju) / _FD_STEP
        hess = jac.T @ jac - 0.5 * (second_e + second_e.T)
        w, v = np.linalg.eigh(hess)
        scale = float(np.max(np.abs(w))) or 1.0
        newton_step = v @ ((v.T @ g) / (np.abs(w) + max(mu, 1e-15 * scale)))
        gauss = np.linalg.lstsq(jac, e, rcond=1e-15)[0]
        best = None
        best2 = err2
        for step in (newton_step, gauss, 2.0 * gauss):
            if np.all(np.isfinite(step)):
                trial = moved(q, step)
                te, t2 = error(trial)
                if t2 < best2:
                    best, best2 = (trial, te), t2
        if singular:
            off = np.eye(3) - np.outer(u, u)
            system = np.vstack([off @ jac, second_u])
            rhs = np.concatenate([off @ e, -ju])
            fold = np.linalg.lstsq(system, rhs, rcond=1e-15)[0]
            if np.all(np.isfinite(fold)):
                # The fold step with u frozen misses the regular directions at first order:
                # a Gauss-Newton correction of the residual off the new null direction follows.
                trial = moved(q, fold)
                te, t2 = error(trial)
                tj = jacobian(trial)
                limit = max(best2, noise2)
                if t2 <= limit and np.linalg.norm(tj.T @ u) < 0.5 * np.linalg.norm(ju):
                    best, best2 = (trial, te), t2
                tu = np.linalg.svd(tj)[0][:, -1]
                trial = moved(trial, np.linalg.lstsq(tj, te - tu * (tu @ te), rcond=1e-15)[0])
                te, t2 = error(trial)
                if t2 < best2 or (t2 <= limit and np.linalg.norm(jacobian(trial).T @ u) < 0.5 * np.linalg.norm(ju)):
                    best, best2 = (trial, te), t2
        if best is None:
            fails += 1
            mu = max(10.0 * mu, 1e-9 * scale)
            continue
        (q, e), err2 = best, best2
        jac = jacobian(q)
        fails, mu = 0, mu * 0.1
    return q, err2, it

