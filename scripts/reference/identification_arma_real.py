#!/usr/bin/python3
"""Reference ARMA fits of short real series for tests/identification, by statsmodels.

The series are the classic ones statsmodels ships (public domain or in its BSD-licensed
package), each shorter than 350 samples, where a fit with an MA term must still work:
  sunspots   yearly sunspot numbers 1700-2008 (309)
  nile       yearly Nile flow at Aswan 1871-1970 (100)
  inflation  US quarterly CPI inflation 1959Q1-2009Q3 (macrodata `infl`, 203)

For every ARMA(p, q) below, statsmodels' exact-likelihood ARIMA(p, 0, q):
  trend = "c"  the mean estimated by maximum likelihood with the coefficients
  trend = "n"  on the series minus its sample mean (the mean as a removed, known constant)
and for yule_walker its textbook ("mle": autocovariance over n) and adjusted (n - k) forms.
The fits start from statsmodels' default start and from 30 random ones; the best log-likelihood
is kept (statsmodels' default start alone stops at a local optimum on some of these).

Writes, under tests/reference/identification/:
  arma_real_<name>.csv         one value per line
  arma_real_reference.csv      series,quantity,index,value

Run with Debian's Python: /usr/bin/python3 scripts/reference/identification_arma_real.py
"""
import pathlib
import warnings

import numpy as np
import statsmodels.api as sm
from statsmodels.regression.linear_model import yule_walker
from statsmodels.tsa.arima.model import ARIMA
from statsmodels.tsa.statespace.tools import constrain_stationary_univariate

OUT = pathlib.Path(__file__).resolve().parents[2] / "tests" / "reference" / "identification"
ORDERS = [(1, 1), (2, 1), (1, 2), (2, 2), (3, 2)]


def series():
    sun = sm.datasets.sunspots.load_pandas().data["SUNACTIVITY"].to_numpy(float)
    nile = sm.datasets.nile.load_pandas().data["volume"].to_numpy(float)
    infl = sm.datasets.macrodata.load_pandas().data["infl"].to_numpy(float)
    return {"sunspots": sun, "nile": nile, "inflation": infl}


def best_fit(x, order, trend, rng):
    """The highest log-likelihood over statsmodels' default start and 30 random stationary and
    invertible ones, refined from the best: from its default start alone statsmodels stops at a
    local maximum on some of these (sunspots ARMA(3,2): -1304.06 against -1283.79)."""
    p, q = order
    head = [x.mean()] if trend == "c" else []
    starts = [None] + [np.r_[head, constrain_stationary_univariate(rng.uniform(-2, 2, p)) if p
                             else [], -constrain_stationary_univariate(rng.uniform(-2, 2, q)) if q
                             else [], x.var()] for _ in range(30)]
    best = None
    for start in starts:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                res = ARIMA(x, order=(p, 0, q), trend=trend).fit(start_params=start)
            except Exception:  # noqa: BLE001 - a start statsmodels rejects is just skipped
                continue
        if admissible(res) and (best is None or res.llf > best.llf):
            best = res
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        refined = ARIMA(x, order=(p, 0, q), trend=trend).fit(
            start_params=best.params, method_kwargs={"maxiter": 2000, "gtol": 1e-10})
    return refined if admissible(refined) and refined.llf >= best.llf else best


def admissible(res):
    """Strictly stationary and invertible, with a finite likelihood: a random start can walk onto
    the boundary, where statsmodels' likelihood degenerates (it reported log L = 0 there)."""
    roots = np.r_[np.abs(res.arroots) if len(res.arroots) else [], np.abs(res.maroots) if
                  len(res.maroots) else []]
    return np.isfinite(res.llf) and res.llf != 0.0 and bool(np.all(roots > 1.0 + 1e-8))


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(20261218)
    rows = []

    def put(name, quantity, values):
        for i, v in enumerate(np.atleast_1d(values)):
            rows.append(f"{name},{quantity},{i},{float(v):.17g}")

    for name, x in series().items():
        np.savetxt(OUT / f"arma_real_{name}.csv", x, fmt="%.17g")
        for p in (1, 2, 3):
            for method in ("mle", "adjusted"):
                rho, sigma = yule_walker(x, order=p, method=method, demean=True)
                put(name, f"yule_walker_{method}_{p}_ar", rho)
                put(name, f"yule_walker_{method}_{p}_sigma2", sigma * sigma)
        for p, q in ORDERS:
            tag = f"arma{p}{q}"
            res = best_fit(x, (p, q), "c", rng)
            # params: const, ar..., ma..., sigma2
            put(name, f"{tag}_ml_mean", res.params[0])
            put(name, f"{tag}_ml_ar", res.params[1:1 + p])
            put(name, f"{tag}_ml_ma", res.params[1 + p:1 + p + q])
            put(name, f"{tag}_ml_sigma2", res.params[-1])
            put(name, f"{tag}_ml_llf", res.llf)
            put(name, f"{tag}_ml_aic", res.aic)
            put(name, f"{tag}_ml_bic", res.bic)
            res = best_fit(x - x.mean(), (p, q), "n", rng)
            put(name, f"{tag}_sample_ar", res.params[:p])
            put(name, f"{tag}_sample_ma", res.params[p:p + q])
            put(name, f"{tag}_sample_sigma2", res.params[-1])
            put(name, f"{tag}_sample_llf", res.llf)

    with open(OUT / "arma_real_reference.csv", "w") as f:
        f.write("series,quantity,index,value\n")
        f.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
