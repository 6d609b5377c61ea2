#!/usr/bin/python3
"""Reference AR / ARMA estimates for tests/identification, computed with statsmodels.

Series:
  paper_arma21  the offset model of Marselli et al. (section 4.2):
                    b_{k+1} = [[1, 1], [-0.5, 0]] b_k + [1.1, -0.5]' w_k,  offset = b1,
                    var(w) = 1e-2.
                Eliminating b2 gives b1_k - b1_{k-1} + 0.5 b1_{k-2} = 1.1 w_{k-1} - 0.5 w_{k-2},
                i.e. ARMA(2,1) with AR polynomial 1 - L + 0.5 L^2, innovation e_k = 1.1 w_{k-1}
                (variance 1.21e-2) and MA polynomial 1 + theta L with theta = -0.5 / 1.1.
                check_paper_arma_form() verifies this numerically (impulse responses and
                autocovariances of the two forms agree).
  ar1           x_k = 0.8 x_{k-1} + e_k, var(e) = 0.25.
  white         N(0, 1), for the Ljung-Box check with model_df.

Writes, under tests/reference/identification/:
  arma_series_<name>.csv  one value per line
  arma_reference.csv      series,quantity,index,value

Run with Debian's Python: /usr/bin/python3 scripts/reference/identification_arma.py
"""
import pathlib
import warnings

import numpy as np
from statsmodels.regression.linear_model import burg, yule_walker
from statsmodels.stats.diagnostic import acorr_ljungbox
from statsmodels.tsa.arima.model import ARIMA
from statsmodels.tsa.arima_process import arma_acovf

OUT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "reference" / "identification"

PAPER_PHI = np.array([[1.0, 1.0], [-0.5, 0.0]])
PAPER_G = np.array([1.1, -0.5])
PAPER_W_VARIANCE = 1e-2
PAPER_AR = np.array([1.0, -0.5])          # x_k = 1.0 x_{k-1} - 0.5 x_{k-2} + ...
PAPER_MA = np.array([-0.5 / 1.1])
PAPER_SIGMA2 = 1.1 ** 2 * PAPER_W_VARIANCE


def check_paper_arma_form():
    # Impulse response of the state-space form, driven by w_0 = 1 (offset b1 at k = 1, 2, ...).
    state = PAPER_G.copy()
    ss_response = []
    for _ in range(60):
        ss_response.append(state[0])
        state = PAPER_PHI @ state
    # Impulse response of the ARMA form driven by e_1 = 1.1 (e_k = 1.1 w_{k-1}).
    psi = [1.0, PAPER_MA[0] + PAPER_AR[0]]
    for k in range(2, 60):
        psi.append(PAPER_AR[0] * psi[k - 1] + PAPER_AR[1] * psi[k - 2])
    arma_response = 1.1 * np.array(psi)
    assert np.allclose(ss_response, arma_response, rtol=0, atol=1e-14), "impulse responses differ"
    # Autocovariances: state-space by the discrete Lyapunov equation, ARMA by statsmodels.
    from scipy.linalg import solve_discrete_lyapunov
    P = solve_discrete_lyapunov(PAPER_PHI, PAPER_W_VARIANCE * np.outer(PAPER_G, PAPER_G))
    ss_acov = [(np.linalg.matrix_power(PAPER_PHI, k) @ P)[0, 0] for k in range(10)]
    arma_acov = arma_acovf(np.r_[1, -PAPER_AR], np.r_[1, PAPER_MA], nobs=10, sigma2=PAPER_SIGMA2)
    assert np.allclose(ss_acov, arma_acov, rtol=1e-12, atol=0), "autocovariances differ"


def simulate_paper_offset(rng, n, burn=500):
    state = np.zeros(2)
    out = np.empty(n + burn)
    for k in range(n + burn):
        out[k] = state[0]
        state = PAPER_PHI @ state + PAPER_G * np.sqrt(PAPER_W_VARIANCE) * rng.standard_normal()
    return out[burn:]


def simulate_ar1(rng, n, phi=0.8, sigma=0.5):
    x = np.empty(n)
    x[0] = sigma / np.sqrt(1 - phi * phi) * rng.standard_normal()
    for k in range(1, n):
        x[k] = phi * x[k - 1] + sigma * rng.standard_normal()
    return x


def main():
    check_paper_arma_form()
    OUT.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(19970916)
    series = {
        "paper_arma21": (simulate_paper_offset(rng, 4000), (2, 1)),
        "ar1": (simulate_ar1(rng, 3000), (1, 0)),
        "white": (rng.standard_normal(2000), None),
    }
    rows = []

    def put(name, quantity, values):
        for i, v in enumerate(np.atleast_1d(values)):
            rows.append(f"{name},{quantity},{i},{float(v):.17g}")

    for name, (x, order) in series.items():
        np.savetxt(OUT / f"arma_series_{name}.csv", x, fmt="%.17g")
        for p in (1, 2, 4):
            rho, sigma = yule_walker(x, order=p, method="adjusted", demean=True)
            put(name, f"yule_walker_adjusted_{p}_ar", rho)
            put(name, f"yule_walker_adjusted_{p}_sigma", sigma)
            rho, sigma = yule_walker(x, order=p, method="mle", demean=True)
            put(name, f"yule_walker_mle_{p}_ar", rho)
            put(name, f"yule_walker_mle_{p}_sigma", sigma)
            ar, sigma2 = burg(x, order=p, demean=True)
            put(name, f"burg_{p}_ar", ar)
            put(name, f"burg_{p}_sigma2", sigma2)
        for lags, model_df in ((10, 0), (20, 3)):
            lb = acorr_ljungbox(x, lags=[lags], model_df=model_df, return_df=True)
            put(name, f"ljung_box_{lags}_{model_df}_stat", lb["lb_stat"].iloc[0])
            put(name, f"ljung_box_{lags}_{model_df}_pvalue", lb["lb_pvalue"].iloc[0])
        if order is None:
            continue
        p, q = order
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a convergence warning would make the reference moot
            res = ARIMA(x, order=(p, 0, q), trend="n").fit()
            # statsmodels' default standard errors are OPG; "approx" is its numerical Hessian,
            # the same estimator as ours.
            res_hessian = ARIMA(x, order=(p, 0, q), trend="n").fit(cov_type="approx")
        # statsmodels orders params as ar..., ma..., sigma2
        put(name, "arima_ar", res.params[:p])
        if q:
            put(name, "arima_ma", res.params[p:p + q])
        put(name, "arima_sigma2", res.params[-1])
        put(name, "arima_llf", res.llf)
        put(name, "arima_bse_opg", res.bse)
        put(name, "arima_bse_hessian", res_hessian.bse)

    with open(OUT / "arma_reference.csv", "w") as f:
        f.write("series,quantity,index,value\n")
        f.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
