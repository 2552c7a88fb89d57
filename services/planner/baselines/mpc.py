"""Nonlinear MPC with CasADi and IPOPT: the paper's "traditional MPC" baseline.

A unicycle over N steps of ``dt_s`` (the same 1.5 s horizon as DO-MPPI, coarser steps), multiple
shooting (the states are decision variables tied by RK4 dynamics constraints), velocity and
acceleration limits as hard bounds. It tracks reference points spaced along the path at the
speed limit and the path's heading there, penalises control changes, and treats obstacles as soft constraints at their
*current, un-predicted* positions: people from the tracks and the nearest scan returns, each a
circle the robot's circumscribed circle must clear, with a heavily weighted slack. The problem is
built once (CasADi Opti with parameters) and warm-started from the previous solution shifted by a
step. It is re-solved every ``solve_every_s``; between solves the plan's next control is applied.
A failed solve (IPOPT not converging, or infeasible) keeps following the last feasible plan; after
``max_failures`` failures in a row the robot stops. Failures are counted.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from dompi.planning import Command, Observation, Status

from ..params import MPCParams, PlannerParams, load_params


class MPC:
    name = "mpc"

    def __init__(self, params: PlannerParams | None = None):
        params = params or load_params()
        self.p: MPCParams = params.mpc
        self.lim = params.limits
        self._build()
        self.failures = 0
        self.solves = 0

    # ------------------------------------------------------------------ the problem, once

    def _build(self) -> None:
        p, lim = self.p, self.lim
        N, M = p.steps, p.obstacle_slots
        opti = ca.Opti()
        X = opti.variable(3, N + 1)
        U = opti.variable(2, N)
        S = opti.variable(M, N)                      # obstacle slacks
        x0 = opti.parameter(3)
        u_prev = opti.parameter(2)
        ref = opti.parameter(3, N)                   # x, y and the path's heading there
        obst = opti.parameter(3, M)                  # x, y, clearance radius
        r_robot = opti.parameter()

        def f(x, u):
            return ca.vertcat(u[0] * ca.cos(x[2]), u[0] * ca.sin(x[2]), u[1])

        cost = 0
        opti.subject_to(X[:, 0] == x0)
        for k in range(N):
            xk, uk = X[:, k], U[:, k]
            k1 = f(xk, uk)
            k2 = f(xk + p.dt_s / 2 * k1, uk)
            k3 = f(xk + p.dt_s / 2 * k2, uk)
            k4 = f(xk + p.dt_s * k3, uk)
            opti.subject_to(X[:, k + 1] == xk + p.dt_s / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
            du = uk - (u_prev if k == 0 else U[:, k - 1])
            opti.subject_to(opti.bounded(-lim.accel_mps2 * p.dt_s, du[0], lim.accel_mps2 * p.dt_s))
            opti.subject_to(opti.bounded(-lim.yaw_accel_rps2 * p.dt_s, du[1], lim.yaw_accel_rps2 * p.dt_s))
            e = X[:2, k + 1] - ref[:2, k]
            cost += p.track_weight * ca.sumsqr(e) + p.du_weight * ca.sumsqr(du)
            cost += p.heading_weight * (1 - ca.cos(X[2, k + 1] - ref[2, k]))
            for m in range(M):
                d2 = ca.sumsqr(X[:2, k + 1] - obst[:2, m])
                opti.subject_to(d2 >= (obst[2, m] + r_robot) ** 2 - S[m, k])
            cost += p.slack_weight * ca.sumsqr(S[:, k])
        opti.subject_to(opti.bounded(lim.v_min_mps, U[0, :], lim.v_max_mps))
        opti.subject_to(opti.bounded(-lim.w_max_rps, U[1, :], lim.w_max_rps))
        opti.subject_to(ca.vec(S) >= 0)
        opti.minimize(cost)
        opti.solver("ipopt", {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                              "ipopt.max_iter": p.max_iterations, "ipopt.tol": 1e-4,
                              "ipopt.acceptable_tol": 1e-2})
        self.opti, self.X, self.U, self.S = opti, X, U, S
        self.x0, self.u_prev, self.ref, self.obst, self.r_robot = x0, u_prev, ref, obst, r_robot

    # ------------------------------------------------------------------ per episode / step

    def reset(self, rng: np.random.Generator) -> None:
        N = self.p.steps
        self.plan_u = np.zeros((2, N))
        self.plan_x = None
        self.plan_age = 0
        self.failures = 0
        self.consecutive_failures = 0
        self.solves = 0
        self.last_solve_t = -math.inf
        self.last_u = np.zeros(2)
        self._progress = 0

    def plan(self, obs: Observation) -> Command:
        x, y, th = (float(v) for v in obs.pose)
        if math.hypot(obs.goal.x - x, obs.goal.y - y) <= obs.goal.tolerance:
            return Command(0.0, 0.0, {"status": Status.GOAL_REACHED.value})
        if obs.t - self.last_solve_t >= self.p.solve_every_s - 1e-9:
            self._solve(obs, x, y, th)
        index = min(self.plan_age, self.p.steps - 1)
        if self.consecutive_failures > self.p.max_failures:
            return Command(0.0, 0.0, {"status": f"solver failed {self.consecutive_failures} times"})
        v, w = self.plan_u[:, index]
        self.last_u = np.array([v, w])
        return Command(float(v), float(w), {"status": "ok" if not self.consecutive_failures
                                            else "holding the last feasible plan"})

    def _solve(self, obs: Observation, x, y, th) -> None:
        p = self.p
        opti = self.opti
        steps_since = max(int(round((obs.t - self.last_solve_t) / p.dt_s)), 1) \
            if math.isfinite(self.last_solve_t) else 0
        self.last_solve_t = obs.t
        opti.set_value(self.x0, [x, y, th])
        opti.set_value(self.u_prev, self.last_u)
        opti.set_value(self.ref, self._reference(obs, x, y))
        opti.set_value(self.obst, self._obstacles(obs, x, y))
        opti.set_value(self.r_robot, obs.footprint.circumscribed_radius)
        # warm start: the previous plan shifted by the steps that went by
        u0 = np.hstack([self.plan_u[:, steps_since:], np.repeat(self.plan_u[:, -1:], steps_since, 1)])
        opti.set_initial(self.U, u0)
        if self.plan_x is not None:
            opti.set_initial(self.X, np.hstack([self.plan_x[:, steps_since:],
                                                np.repeat(self.plan_x[:, -1:], steps_since, 1)]))
        else:
            opti.set_initial(self.X, np.tile([[x], [y], [th]], (1, p.steps + 1)))
        self.solves += 1
        try:
            sol = opti.solve()
            self.plan_u = np.array(sol.value(self.U)).reshape(2, p.steps)
            self.plan_x = np.array(sol.value(self.X)).reshape(3, p.steps + 1)
            self.plan_age = 0
            self.consecutive_failures = 0
        except RuntimeError:
            self.failures += 1
            self.consecutive_failures += 1
            self.plan_age += steps_since  # follow the last feasible plan on

    def _reference(self, obs: Observation, x: float, y: float) -> np.ndarray:
        """N points along the path, spaced by what v_max covers in a step, from the robot on."""
        path = obs.path[:, :2] if len(obs.path) else np.array([[obs.goal.x, obs.goal.y]])
        seg = path[self._progress:self._progress + 400]
        self._progress += int(np.argmin(np.hypot(seg[:, 0] - x, seg[:, 1] - y)))
        rest = path[self._progress:]
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(rest, axis=0).T))])
        want = self.lim.v_max_mps * self.p.dt_s * np.arange(1, self.p.steps + 1)
        d = np.diff(rest, axis=0)
        if len(d):
            heading = np.unwrap(np.append(np.arctan2(d[:, 1], d[:, 0]), np.arctan2(d[-1, 1], d[-1, 0])))
        else:  # at the end of the path: hold the heading it ends with
            heading = np.full(len(rest), float(obs.path[-1, 2]) if len(obs.path) else 0.0)
        return np.vstack([np.interp(want, s, rest[:, 0]), np.interp(want, s, rest[:, 1]),
                          np.interp(want, s, heading)])

    def _obstacles(self, obs: Observation, x: float, y: float) -> np.ndarray:
        """People (tracks, where they are now) first, then the nearest scan returns thinned to one
        per ``return_spacing_m``; unused slots far away."""
        p = self.p
        items = [(t.x, t.y, t.radius + p.margin_m) for t in obs.tracks
                 if math.hypot(t.x - x, t.y - y) < p.obstacle_range_m]
        if obs.scan is not None:
            sx, sy, sth = obs.scan_pose
            r = obs.scan.ranges.astype(np.float64)
            ok = np.isfinite(r) & (r < p.obstacle_range_m)
            ang = obs.scan.angle_min + obs.scan.angle_increment * np.nonzero(ok)[0] + sth
            pts = np.column_stack([sx + r[ok] * np.cos(ang), sy + r[ok] * np.sin(ang)])
            if len(pts):
                keys = np.unique(np.floor(pts / p.return_spacing_m).astype(np.int64), axis=0,
                                 return_index=True)[1]
                pts = pts[keys]
                pts = pts[np.argsort(np.hypot(pts[:, 0] - x, pts[:, 1] - y))]
                items += [(px, py, p.margin_m) for px, py in pts]
        items = items[:p.obstacle_slots]
        items += [(x + 1e3, y + 1e3, 0.0)] * (p.obstacle_slots - len(items))
        return np.array(items, dtype=np.float64).T
