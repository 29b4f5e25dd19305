"""Wind uncertainty learned from forecast-vs-measured profiles (the paper's Section 4.2.2).

A difference profile d = measured - forecast on an altitude grid z (M points, m above the site) is a
linear expansion in J Gaussian basis functions phi_j(z) = exp(-(z - c_j)^2 / (2 s^2)) plus white noise:
d = Phi w + e, w ~ N(mu, Sigma), e ~ N(0, beta^-1 I_M). mu is the pseudo-inverse fit of the mean
difference (53); Sigma and beta maximise the marginal likelihood
prod_n N(d_n | Phi mu, beta^-1 I + Phi Sigma Phi^T) by expectation-maximisation (54)-(57), in the
corrected forms of READING_NOTES (I is M x M, the noise counts N M samples, the symmetric Sigma update).
Each wind component (east, north, optionally up) and each forecast lead time has its own model.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike

COMPONENTS = ("east", "north", "up")
MIN_NOISE_VARIANCE = 1e-8
"""(m/s)^2: floors of the noise variance and of Sigma's diagonal, so that a component without any
forecast error (identical profiles) still gives a proper, near-zero model instead of NaN."""


def basis_matrix(z: np.ndarray, centres: np.ndarray, width: float) -> np.ndarray:
    """Phi, shape (M, J): phi_j(z_m) (eq. 44 with its bracket where it belongs)."""
    z, centres = np.asarray(z, float), np.asarray(centres, float)
    return np.exp(-((z[:, None] - centres[None, :]) ** 2) / (2 * width**2))


def log_likelihood(d: np.ndarray, phi: np.ndarray, mu: np.ndarray, sigma: np.ndarray, beta: float) -> float:
    """Marginal log-likelihood sum_n ln N(d_n | Phi mu, beta^-1 I + Phi Sigma Phi^T), d (N, M)."""
    n, m = d.shape
    cov = np.eye(m) / beta + phi @ sigma @ phi.T
    chol = np.linalg.cholesky(cov)
    resid = np.linalg.solve(chol, (d - phi @ mu).T)
    return float(-0.5 * np.sum(resid**2) - n * np.sum(np.log(np.diag(chol))) - 0.5 * n * m * np.log(2 * np.pi))


@dataclass
class ComponentFit:
    """mu (J,), Sigma (J, J), beta (1 / noise variance, s^2/m^2), and the EM history."""
    mu: np.ndarray
    sigma: np.ndarray
    beta: float
    log_likelihood: list = field(default_factory=list)
    iterations: int = 0
    converged: bool = False


def fit_component(d: np.ndarray, phi: np.ndarray, tol: float = 1e-8, max_iter: int = 2000) -> ComponentFit:
    """Maximum-likelihood mu (53) and EM for Sigma and beta (54)-(57). d: (N, M) differences."""
    d = np.asarray(d, float)
    n, m = d.shape
    j = phi.shape[1]
    mu = np.linalg.pinv(phi) @ d.mean(axis=0)
    # Start from least-squares weights: their scatter for Sigma, the residual for beta.
    w_ls = np.linalg.lstsq(phi, d.T, rcond=None)[0].T
    sigma = np.cov(w_ls, rowvar=False) + 1e-6 * np.eye(j)
    resid = d - w_ls @ phi.T
    beta = 1.0 / max(np.mean(resid**2), MIN_NOISE_VARIANCE)
    ptp = phi.T @ phi
    history = [log_likelihood(d, phi, mu, sigma, beta)]
    converged = False
    for _ in range(max_iter):
        sigma_inv = np.linalg.inv(sigma)
        s = np.linalg.inv(sigma_inv + beta * ptp)                                   # (50)
        means = (s @ (beta * phi.T @ d.T + (sigma_inv @ mu)[:, None])).T            # (54), (N, J)
        second = n * s + means.T @ means                                            # sum of (55)
        # (56): each profile has M points, so the noise is averaged over N M samples.
        noise = (np.sum(d * d) - 2 * np.sum(d * (means @ phi.T)) + np.trace(ptp @ second)) / (n * m)
        beta = 1.0 / max(noise, MIN_NOISE_VARIANCE)
        mean_w = means.sum(axis=0)
        sigma = (second - np.outer(mu, mean_w) - np.outer(mean_w, mu)) / n + np.outer(mu, mu)   # (57)
        sigma = 0.5 * (sigma + sigma.T) + MIN_NOISE_VARIANCE * np.eye(j)
        history.append(log_likelihood(d, phi, mu, sigma, beta))
        change = history[-1] - history[-2]
        roundoff = 1e-12 * abs(history[-2])
        if change < -roundoff:
            # EM never lowers the likelihood: a fall is a numerical breakdown (too many basis
            # functions for the profiles), not convergence.
            break
        if change <= tol * abs(history[-1]):
            converged = True
            break
    return ComponentFit(mu, sigma, float(beta), history, len(history) - 1, converged)


@dataclass
class WindModel:
    """A fitted (or placeholder) wind-uncertainty model for one forecast lead time.

    heights : (M,) m above the launch site.  centres : (J,) m.  width : basis width s, m.
    components : name -> ComponentFit.  against_forecast : the differences it models are measured minus
    forecast (a forecast's error); False for measured minus still air (the wind itself, for a flight
    with no forecast).
    """
    heights: np.ndarray
    centres: np.ndarray
    width: float
    components: dict
    lead_time_h: float = 0.0
    n_profiles: int = 0
    description: str = ""
    against_forecast: bool = True

    @property
    def phi(self) -> np.ndarray:
        return basis_matrix(self.heights, self.centres, self.width)

    def sample(self, rng: np.random.Generator, n: int | None = None, noise: bool = False) -> dict[str, np.ndarray]:
        """Difference profiles drawn from (46) on ``heights``: name -> (n, M) array (or (M,) if n is None).

        With ``noise`` the white noise of variance 1/beta is added (the paper's "more realistic" option).
        """
        phi = self.phi
        count = 1 if n is None else n
        out = {}
        for name in COMPONENTS:
            fit = self.components.get(name)
            if fit is None:
                continue
            w = rng.multivariate_normal(fit.mu, fit.sigma, size=count, method="cholesky")
            d = w @ phi.T
            if noise:
                d = d + rng.normal(0.0, fit.beta**-0.5, size=d.shape)
            out[name] = d[0] if n is None else d
        return out

    def conditioned(self, heights: ArrayLike, differences: Mapping[str, ArrayLike], variance: ArrayLike) -> WindModel:
        """This model given differences measured at ``heights`` (K,) m above the site: name -> (K,) m/s,
        each with a measurement ``variance`` (K,) (m/s)^2 besides the model's white noise. The weights'
        Gaussian posterior (covariance form: Sigma may be near singular), so that draws at the heights
        not yet flown through move with their correlation to the ones measured."""
        z = np.asarray(heights, float)
        phi = basis_matrix(z, self.centres, self.width)
        components = dict(self.components)
        for name, d in differences.items():
            fit = self.components[name]
            cov = phi @ fit.sigma @ phi.T + np.diag(np.asarray(variance, float) + 1.0 / fit.beta)
            gain = np.linalg.solve(cov, phi @ fit.sigma).T
            sigma = fit.sigma - gain @ phi @ fit.sigma
            components[name] = ComponentFit(fit.mu + gain @ (np.asarray(d, float) - phi @ fit.mu),
                                            0.5 * (sigma + sigma.T), fit.beta, iterations=fit.iterations,
                                            converged=fit.converged)
        return replace(self, components=components,
                       description=f"{self.description}; conditioned on {z.size} measured heights")

    def covariance(self, name: str, noise: bool = False) -> np.ndarray:
        """Model covariance of the difference profile on ``heights``, (M, M)."""
        fit = self.components[name]
        cov = self.phi @ fit.sigma @ self.phi.T
        return cov + np.eye(len(self.heights)) / fit.beta if noise else cov

    def to_dict(self) -> dict:
        return {
            "format": "rocket_sim wind model 1",
            "description": self.description,
            "lead_time_h": self.lead_time_h,
            "against": "forecast" if self.against_forecast else "still air",
            "n_profiles": self.n_profiles,
            "heights_m": self.heights.tolist(),
            "basis": {"centres_m": self.centres.tolist(), "width_m": self.width},
            "components": {name: {"mu": fit.mu.tolist(), "sigma": fit.sigma.tolist(), "beta": fit.beta,
                                  "em_iterations": fit.iterations, "em_converged": fit.converged,
                                  "log_likelihood": fit.log_likelihood[-1] if fit.log_likelihood else None}
                           for name, fit in self.components.items()},
        }

    @classmethod
    def from_dict(cls, data: Mapping) -> WindModel:
        comps = {name: ComponentFit(np.array(c["mu"]), np.array(c["sigma"]), float(c["beta"]),
                                    iterations=c.get("em_iterations", 0), converged=c.get("em_converged", False))
                 for name, c in data["components"].items()}
        return cls(np.array(data["heights_m"]), np.array(data["basis"]["centres_m"]), float(data["basis"]["width_m"]),
                   comps, float(data.get("lead_time_h", 0.0)), int(data.get("n_profiles", 0)),
                   data.get("description", ""), data.get("against", "forecast") == "forecast")


def fit(differences: Mapping[str, np.ndarray], heights: ArrayLike, n_basis: int = 12, width: float | None = None,
        lead_time_h: float = 0.0, description: str = "", max_iter: int = 2000) -> WindModel:
    """Fit a WindModel from difference profiles: name -> (N, M) on ``heights`` (m above the site).

    Basis centres are evenly spaced over the grid; the width defaults to their spacing.
    """
    heights = np.asarray(heights, float)
    centres = np.linspace(heights[0], heights[-1], n_basis)
    width = float(width or (centres[1] - centres[0]))
    phi = basis_matrix(heights, centres, width)
    comps, counts = {}, set()
    for name, d in differences.items():
        if name not in COMPONENTS:
            raise ValueError(f"unknown wind component '{name}' (known: {', '.join(COMPONENTS)})")
        d = np.asarray(d, float)
        if d.ndim != 2 or d.shape[1] != heights.size:
            raise ValueError(f"component '{name}': expected (profiles, {heights.size}) differences, got {d.shape}")
        if d.shape[0] < 2:
            raise ValueError(f"component '{name}': at least two profile pairs are needed, got {d.shape[0]}")
        comps[name] = fit_component(d, phi, max_iter=max_iter)
        counts.add(d.shape[0])
    return WindModel(heights, centres, width, comps, lead_time_h, max(counts), description)
